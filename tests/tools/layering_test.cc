// The layering rules of ../shared/ARCHITECTURE.md, checked on the source tree itself:
//  - sim/ includes nothing from perception/ or nav/;
//  - nav/ (outside nav/io/) includes only the standard library, Eigen and nav/ itself;
//  - only sim/ includes Bullet or OSMesa/GL headers.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Include {
  std::string file;
  int line;
  std::string target;  // what is between the quotes or angle brackets
};

std::vector<Include> IncludesUnder(const std::string& folder) {
  std::vector<Include> out;
  const fs::path root = fs::path(ROVER_SOURCE_DIR) / folder;
  if (!fs::exists(root)) return out;
  const std::regex inc(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"])");
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const auto ext = entry.path().extension().string();
    if (ext != ".h" && ext != ".hpp" && ext != ".cc" && ext != ".cpp") continue;
    std::ifstream in(entry.path());
    std::string text;
    int n = 0;
    while (std::getline(in, text)) {
      ++n;
      std::smatch m;
      if (std::regex_search(text, m, inc)) out.push_back({entry.path().string(), n, m[1]});
    }
  }
  return out;
}

bool IsBulletOrGl(const std::string& t) {
  static const std::regex re(
      R"(^(btBulletDynamicsCommon|btBulletCollisionCommon|BulletCollision/|BulletDynamics/|LinearMath/|bullet/|GL/|GLES|EGL/|osmesa))");
  return std::regex_search(t, re);
}

bool IsStandardHeader(const std::string& t) {
  // C++ standard headers have no extension; C compatibility headers start with 'c'.
  return t.find('.') == std::string::npos && t.find('/') == std::string::npos;
}

std::string Describe(const Include& i) { return i.file + ":" + std::to_string(i.line) + ": " + i.target; }

}  // namespace

TEST_CASE("sim/ includes nothing from perception/ or nav/") {
  for (const auto& i : IncludesUnder("sim")) {
    INFO(Describe(i));
    CHECK_FALSE(i.target.rfind("perception/", 0) == 0);
    CHECK_FALSE(i.target.rfind("nav/", 0) == 0);
  }
}

TEST_CASE("nav/ outside its io code includes only the standard library, Eigen and nav/") {
  const auto includes = IncludesUnder("nav");
  CHECK_FALSE(includes.empty());
  for (const auto& i : includes) {
    if (i.file.find("/nav/io/") != std::string::npos) continue;
    INFO(Describe(i));
    const bool allowed = IsStandardHeader(i.target) || i.target.rfind("Eigen/", 0) == 0 ||
                         i.target.rfind("nav/", 0) == 0;
    CHECK(allowed);
  }
}

TEST_CASE("only sim/ includes Bullet or OSMesa headers") {
  for (const char* folder : {"nav", "perception", "tools", "tests"}) {
    for (const auto& i : IncludesUnder(folder)) {
      INFO(Describe(i));
      CHECK_FALSE(IsBulletOrGl(i.target));
    }
  }
}

TEST_CASE("the include scanner sees a Bullet header as Bullet") {
  CHECK(IsBulletOrGl("btBulletDynamicsCommon.h"));
  CHECK(IsBulletOrGl("GL/osmesa.h"));
  CHECK(IsBulletOrGl("BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h"));
  CHECK_FALSE(IsBulletOrGl("sim/world.h"));
  CHECK(IsStandardHeader("vector"));
  CHECK_FALSE(IsStandardHeader("octomap/octomap.h"));
}
