#include "tools/atomic_file.h"

#include <unistd.h>

#include <fstream>
#include <stdexcept>

namespace rover::tools {
namespace fs = std::filesystem;

void WriteFileAtomic(const std::string& path, const std::string& contents) {
  const fs::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) fs::create_directories(p.parent_path(), ec);
  const fs::path tmp = p.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot be written");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      fs::remove(tmp, ec);
      throw std::runtime_error(path + ": cannot be written (disk full?)");
    }
  }
  fs::rename(tmp, p, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot be written (" + ec.message() + ")");
  }
}

StagedDirectory::StagedDirectory(const fs::path& final_path) : final_(final_path) {
  const fs::path parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string temporaries
  std::string name = ".";
  name += final_.filename().string();
  name += ".staging-";
  name += std::to_string(::getpid());
  staging_ = parent / name;
  fs::remove_all(staging_, ec);
  if (!fs::create_directories(staging_, ec) || ec)
    throw std::runtime_error(final_.string() + ": cannot create a directory here (" + ec.message() +
                             ")");
}

StagedDirectory::~StagedDirectory() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedDirectory::Commit() {
  std::error_code ec;
  const fs::path old = final_.string() + ".old-" + std::to_string(::getpid());
  const bool had_old = fs::exists(final_);
  if (had_old) fs::rename(final_, old, ec);
  if (ec) throw std::runtime_error(final_.string() + ": cannot replace (" + ec.message() + ")");
  fs::rename(staging_, final_, ec);
  if (ec) {
    if (had_old) fs::rename(old, final_);
    throw std::runtime_error(final_.string() + ": cannot be written (" + ec.message() + ")");
  }
  if (had_old) fs::remove_all(old, ec);
  committed_ = true;
}

}  // namespace rover::tools
