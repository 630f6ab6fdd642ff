// End-to-end: `rover classify` and `rover classifier` through the real binary: bad input exits 2
// with a message naming the file and field, the VLM key never reaches any output, and a cache
// replay reproduces a run's answers exactly. The VLM endpoint is a loopback HTTP server on
// 127.0.0.1 that this test starts (plain sockets: one request per connection).
#include <arpa/inet.h>
#include <doctest/doctest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tools/image_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Run {
  int exit_code;
  std::string out;  // stdout
  std::string err;  // stderr
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("rover_classify_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// runs the binary with `env` prefixed, stdout and stderr kept apart
Run Rover(const std::string& args, const fs::path& dir, const std::string& env = "") {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd =
      "env -u ROVER_VLM_API_KEY -u OPENAI_API_KEY -u ROVER_VLM_BASE_URL -u ROVER_VLM_MODEL " + env +
      " " + std::string(ROVER_BIN) + " " + args + " 2>" + err.string();
  Run r{-1, "", ""};
  FILE* pipe = ::popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = Slurp(err);
  return r;
}

// a textured 640 × 480 test picture
fs::path WriteTestPicture(const fs::path& dir, int w = 640, int h = 480) {
  rover::tools::Image8 img{w, h, 3, {}};
  img.data.resize(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto* p = &img.data[3 * (static_cast<std::size_t>(y) * w + x)];
      const int v = 90 + (y * 120) / h + ((x * 7 + y * 13) % 17);
      p[0] = static_cast<std::uint8_t>(v);
      p[1] = static_cast<std::uint8_t>(v * 3 / 4);
      p[2] = static_cast<std::uint8_t>(v / 2);
    }
  const fs::path path = dir / ("picture-" + std::to_string(w) + "x" + std::to_string(h) + ".png");
  rover::tools::WriteImage(path.string(), img);
  return path;
}

/// A chat-completions endpoint on 127.0.0.1 (ephemeral port) that answers every POST with one
/// fixed completion and keeps what it was sent.
class LoopbackVlm {
 public:
  explicit LoopbackVlm(std::string content) : content_(std::move(content)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    REQUIRE(fd_ >= 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
    REQUIRE(::listen(fd_, 8) == 0);
    socklen_t len = sizeof(addr);
    REQUIRE(::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { Serve(); });
  }
  ~LoopbackVlm() {
    stop_ = true;
    ::shutdown(fd_, SHUT_RDWR);
    ::close(fd_);
    thread_.join();
  }
  std::string base_url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  std::vector<std::string> requests() {
    std::lock_guard<std::mutex> lock(mutex_);
    return requests_;
  }

 private:
  void Serve() {
    while (!stop_) {
      const int c = ::accept(fd_, nullptr, nullptr);
      if (c < 0) return;
      std::string req;
      std::array<char, 65536> buf{};
      // headers, then Content-Length bytes of body
      std::size_t want = std::string::npos;
      while (true) {
        const ssize_t n = ::recv(c, buf.data(), buf.size(), 0);
        if (n <= 0) break;
        req.append(buf.data(), static_cast<std::size_t>(n));
        const std::size_t end = req.find("\r\n\r\n");
        if (end != std::string::npos && want == std::string::npos) {
          std::string lower = req.substr(0, end);
          for (auto& ch : lower) ch = static_cast<char>(std::tolower(ch));
          const std::size_t cl = lower.find("content-length:");
          want = end + 4 + (cl == std::string::npos ? 0 : std::stoul(lower.substr(cl + 15)));
        }
        if (want != std::string::npos && req.size() >= want) break;
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        requests_.push_back(req);
      }
      const std::string body = json{{"id", "chatcmpl-cli"},
                                    {"object", "chat.completion"},
                                    {"choices",
                                     {{{"index", 0},
                                       {"message", {{"role", "assistant"}, {"content", content_}}},
                                       {"finish_reason", "stop"}}}}}
                                   .dump();
      const std::string res =
          "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: " +
          std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
      ::send(c, res.data(), res.size(), MSG_NOSIGNAL);
      ::close(c);
    }
  }

  std::string content_;
  int fd_{-1};
  int port_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mutex_;
  std::vector<std::string> requests_;
};

std::string AllFilesUnder(const fs::path& dir) {
  std::string all;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) all += Slurp(e.path());
  return all;
}

}  // namespace

TEST_CASE("rover classify --image rejects a missing, unreadable or tiny picture with exit 2") {
  const fs::path dir = TempDir("image");
  const Run missing = Rover("classify --image " + (dir / "nope.png").string(), dir);
  CHECK(missing.exit_code == 2);
  CHECK(missing.err.find("nope.png: no such file") != std::string::npos);

  std::ofstream(dir / "garbage.png") << "this is not a PNG file";
  const Run garbage = Rover("classify --image " + (dir / "garbage.png").string(), dir);
  CHECK(garbage.exit_code == 2);
  CHECK(garbage.err.find("garbage.png") != std::string::npos);
  CHECK(garbage.err.find("cannot be read") != std::string::npos);

  std::ofstream(dir / "frame.IMG") << "PDS_VERSION_ID = PDS3\r\nEND\r\n";
  const Run pds = Rover("classify --image " + (dir / "frame.IMG").string(), dir);
  CHECK(pds.exit_code == 2);
  CHECK(pds.err.find("frame.IMG: GDAL cannot read this file") != std::string::npos);

  const fs::path tiny = WriteTestPicture(dir, 40, 30);
  const Run small = Rover("classify --image " + tiny.string(), dir);
  CHECK(small.exit_code == 2);
  CHECK(small.err.find("40x30 px is too small (at least 64 px a side)") != std::string::npos);

  const Run type = Rover("classify --image " + (dir / "picture.bmp").string(), dir);
  CHECK(type.exit_code == 2);
  CHECK(type.err.find("unsupported image type '.bmp'") != std::string::npos);
  // nothing printed on stdout for a refused input
  CHECK(missing.out.empty());
  CHECK(small.out.empty());
  fs::remove_all(dir);
}

TEST_CASE("A corrupt, missing or incompatible model file stops rover classify with exit 2") {
  const fs::path dir = TempDir("model");
  const fs::path picture = WriteTestPicture(dir);
  const fs::path shipped = fs::path(ROVER_SOURCE_DIR) / "assets" / "models" / "rtrees-v4";
  // the shipped model answers
  const Run good =
      Rover("classify --image " + picture.string() + " --model " + shipped.string(), dir);
  REQUIRE_MESSAGE(good.exit_code == 0, good.err);
  CHECK(json::parse(good.out)["source"] == "image:rtrees-v4");

  const fs::path model = dir / "model";
  fs::copy(shipped, model);
  std::ofstream(model / "class.yml.gz", std::ios::trunc) << "not a forest";
  const Run corrupt =
      Rover("classify --image " + picture.string() + " --model " + model.string(), dir);
  CHECK(corrupt.exit_code == 2);
  CHECK(corrupt.err.find("class.yml.gz") != std::string::npos);

  fs::remove(model / "rock.yml.gz");
  fs::copy_file(shipped / "class.yml.gz", model / "class.yml.gz",
                fs::copy_options::overwrite_existing);
  const Run missing =
      Rover("classify --image " + picture.string() + " --model " + model.string(), dir);
  CHECK(missing.exit_code == 2);
  CHECK(missing.err.find("rock.yml.gz: missing") != std::string::npos);

  std::ofstream(model / "model.json", std::ios::trunc) << "{\"name\": \"x\"";
  const Run meta =
      Rover("classify --image " + picture.string() + " --model " + model.string(), dir);
  CHECK(meta.exit_code == 2);
  CHECK(meta.err.find("model.json: not valid JSON") != std::string::npos);

  std::ofstream(model / "model.json", std::ios::trunc)
      << R"({"name": "old", "feature_version": 1, "feature_count": 502})";
  const Run old = Rover("classify --image " + picture.string() + " --model " + model.string(), dir);
  CHECK(old.exit_code == 2);
  CHECK(old.err.find("feature_version 1") != std::string::npos);
  CHECK(old.err.find("retrain") != std::string::npos);

  const Run none = Rover(
      "classify --image " + picture.string() + " --model " + (dir / "no-such-model").string(), dir);
  CHECK(none.exit_code == 2);
  CHECK(none.err.find("model.json: cannot be read") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("Bad configs and arguments are exit 2 with the file, the field and the allowed range") {
  const fs::path dir = TempDir("config");
  const fs::path picture = WriteTestPicture(dir);
  std::ofstream(dir / "vlm-unknown.json")
      << R"({"base_url": "http://127.0.0.1:9/v1", "modle": "x"})";
  const Run unknown = Rover("classify --image " + picture.string() + " --classifier vlm " +
                                "--vlm-config " + (dir / "vlm-unknown.json").string(),
                            dir);
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.err.find("vlm-unknown.json") != std::string::npos);
  CHECK(unknown.err.find("modle") != std::string::npos);

  std::ofstream(dir / "vlm-range.json") << R"({"total_timeout_s": 0.0})";
  const Run range = Rover("classify --image " + picture.string() + " --classifier vlm " +
                              "--vlm-config " + (dir / "vlm-range.json").string(),
                          dir);
  CHECK(range.exit_code == 2);
  CHECK(range.err.find("total_timeout_s") != std::string::npos);

  std::ofstream(dir / "vlm-broken.json") << R"({"model": )";
  const Run broken = Rover("classify --image " + picture.string() + " --classifier vlm " +
                               "--vlm-config " + (dir / "vlm-broken.json").string(),
                           dir);
  CHECK(broken.exit_code == 2);
  CHECK(broken.err.find("vlm-broken.json") != std::string::npos);

  std::ofstream(dir / "spec.json") << R"({"train_scenes": 0})";
  const Run spec = Rover("classifier train --spec " + (dir / "spec.json").string() + " --out " +
                             (dir / "model").string(),
                         dir);
  CHECK(spec.exit_code == 2);
  CHECK(spec.err.find("train_scenes") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "model"));

  std::ofstream(dir / "spec-key.json") << R"({"groups": [{"name": "g", "rock_cover": [0, 1]}]})";
  const Run spec_key = Rover("classifier eval --spec " + (dir / "spec-key.json").string() +
                                 " --out " + (dir / "eval").string(),
                             dir);
  CHECK(spec_key.exit_code == 2);
  CHECK(spec_key.err.find("rock_cover") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "eval"));

  const Run method = Rover("classify --image " + picture.string() + " --classifier oracle", dir);
  CHECK(method.exit_code == 2);
  CHECK(method.err.find("only the image and vlm classifiers see pictures") != std::string::npos);

  const Run verb = Rover("classifier fit", dir);
  CHECK(verb.exit_code == 2);
  CHECK(verb.err.find("expected 'train' or 'eval', got 'fit'") != std::string::npos);

  const Run pose = Rover("classify flat-1 --pose 40,40", dir);
  CHECK(pose.exit_code == 2);
  CHECK(pose.err.find("--pose") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("The VLM key never appears in any output, and a cache replay repeats the answers") {
  const fs::path dir = TempDir("vlm");
  const fs::path picture = WriteTestPicture(dir);
  const std::string key = "sk-cli-leakcheck-7f3e91c2d0b84a65";
  // a server that even echoes the key back in its rationale
  LoopbackVlm server(
      R"({"terrain":"rocky","rock_complexity":0.55,"slope_complexity":0.2,"rationale":"boulders; key )" +
      key + R"("})");
  std::ofstream(dir / "vlm.json") << json{
      {"base_url", server.base_url()}, {"model", "loopback-vlm"}, {"connect_timeout_s", 2.0},
      {"total_timeout_s", 10.0},       {"max_retries", 0},        {"cache_mode", "read-write"},
      {"cache_dir", "cache"}}.dump();
  // terrain caches outside `dir`, so that every file under it is an output of these runs
  const fs::path terrain_cache = TempDir("vlm_terrain_cache");
  const std::string env = "ROVER_VLM_API_KEY=" + key + " ROVER_CACHE_DIR=" + terrain_cache.string();
  const Run first =
      Rover("classify --image " + picture.string() + " --classifier vlm --vlm-config " +
                (dir / "vlm.json").string() + " --out " + (dir / "first.json").string(),
            dir, env);
  REQUIRE_MESSAGE(first.exit_code == 0, first.err);
  // the key went to the server, as the bearer token, and nowhere else
  const auto reqs = server.requests();
  REQUIRE(reqs.size() == 1);
  CHECK(reqs[0].find("Authorization: Bearer " + key) != std::string::npos);
  const json a = json::parse(Slurp(dir / "first.json"));
  CHECK(a["terrain"] == "rocky");
  CHECK(a["rock_complexity"] == doctest::Approx(0.55).epsilon(1e-12));
  CHECK(a["source"] == "vlm:loopback-vlm");

  // a scene pose rendered and sent to the same server
  const Run scene =
      Rover("classify flat-1 --pose 40,40,0 --classifier vlm --vlm-config " +
                (dir / "vlm.json").string() + " --out " + (dir / "scene.json").string(),
            dir, env);
  REQUIRE_MESSAGE(scene.exit_code == 0, scene.err);
  CHECK(server.requests().size() == 2);
  CHECK(json::parse(Slurp(dir / "scene.json"))["terrain"] == "rocky");

  // a replay: no server needed, the same answers exactly
  std::ofstream(dir / "replay.json", std::ios::trunc) << json{
      {"base_url", server.base_url()},
      {"model", "loopback-vlm"},
      {"cache_mode", "replay-only"},
      {"cache_dir", "cache"}}.dump();
  const Run replay =
      Rover("classify --image " + picture.string() + " --classifier vlm --vlm-config " +
                (dir / "replay.json").string() + " --out " + (dir / "replay-out.json").string(),
            dir, env);
  REQUIRE_MESSAGE(replay.exit_code == 0, replay.err);
  CHECK(server.requests().size() == 2);
  const json b = json::parse(Slurp(dir / "replay-out.json"));
  for (const char* field :
       {"ok", "terrain", "rock_complexity", "slope_complexity", "rationale", "source"}) {
    INFO(field);
    CHECK(a[field] == b[field]);
  }
  const Run replay_scene = Rover("classify flat-1 --pose 40,40,0 --classifier vlm --vlm-config " +
                                     (dir / "replay.json").string(),
                                 dir, env);
  REQUIRE_MESSAGE(replay_scene.exit_code == 0, replay_scene.err);
  CHECK(json::parse(replay_scene.out)["rationale"] ==
        json::parse(Slurp(dir / "scene.json"))["rationale"]);
  // a picture the run never sent is a cache miss, an error (exit 1), not a guess
  const fs::path other = WriteTestPicture(dir, 320, 240);
  const Run miss = Rover("classify --image " + other.string() + " --classifier vlm --vlm-config " +
                             (dir / "replay.json").string(),
                         dir, env);
  CHECK(miss.exit_code == 1);
  CHECK(json::parse(miss.out)["status"] == "cache_miss");

  // the key in none of the outputs: stdout, stderr, result files, cache files
  for (const Run* r : {&first, &scene, &replay, &replay_scene, &miss}) {
    CHECK(r->out.find(key) == std::string::npos);
    CHECK(r->err.find(key) == std::string::npos);
  }
  REQUIRE(fs::exists(dir / "cache"));
  CHECK(std::distance(fs::directory_iterator(dir / "cache"), fs::directory_iterator{}) >= 2);
  const std::string everything = AllFilesUnder(dir);
  CHECK(everything.find(key) == std::string::npos);
  CHECK(everything.find("Bearer") == std::string::npos);
  fs::remove_all(dir);
  fs::remove_all(terrain_cache);
}

TEST_CASE("challenging-2's geometric slope value keeps the paper's proportion to the presets") {
  // Table I: challenging-2 (10 octaves, lacunarity 1.5, 1 m) 20.5 deg is 3.2x rocky-3 (same height
  // variation and rock cover) 6.4 deg and 0.70x challenging-3 29.3 deg. With the generator's
  // default persistence 0.5 ours was 0.98x rocky-3 at this pose (2.65 vs 2.72 deg); with the
  // preset's 0.9 it is 2.6x (6.95 deg) and 0.89x challenging-3 (7.82 deg).
  const fs::path dir = TempDir("slope");
  const std::string env = "ROVER_CACHE_DIR=" + (dir / "terrain").string();
  auto slope_at_first_survey_pose = [&](const std::string& scene) {
    const Run r =
        Rover("classify " + scene + " --pose 20,20,0.7854 --classifier geometric", dir, env);
    REQUIRE_MESSAGE(r.exit_code == 0, r.err);
    return json::parse(r.out)["geometric_metrics"]["mean_slope_deg"].get<double>();
  };
  const double rough = slope_at_first_survey_pose("challenging-2");
  const double rocky = slope_at_first_survey_pose("rocky-3");
  const double difficult = slope_at_first_survey_pose("challenging-3");
  CHECK(rough >= 2.0 * rocky);
  CHECK(rough <= difficult);
  fs::remove_all(dir);
}

TEST_CASE("classifier train and eval on a small spec score one-class and transition views apart") {
  const fs::path dir = TempDir("train");
  // two groups (flat plain, steep hills) and a transition from one into the other; coarse
  // scenes and a small forest, so that the whole train + eval takes seconds
  const json group_flat = {{"name", "plain"},
                           {"ground_class", "flat"},
                           {"height_variation_m", {0.2, 0.3}},
                           {"rock_coverage", {0.005, 0.01}},
                           {"rock_max_diameter_m", {0.5, 0.5}}};
  const json group_hills = {{"name", "hills"},
                            {"ground_class", "challenging"},
                            {"height_variation_m", {6.0, 8.0}},
                            {"rock_coverage", {0.02, 0.04}},
                            {"rock_max_diameter_m", {0.5, 0.5}}};
  const json spec = {
      {"name", "tiny"},
      {"train_scenes", 4},
      {"eval_scenes", 2},
      {"train_transition_scenes", 2},
      {"eval_transition_scenes", 2},
      {"poses_per_scene", 2},
      {"scene_size_m", 40.0},
      {"resolution_m", 0.5},
      {"pose_margin_m", 8.0},
      {"validation_every", 0},
      {"transition_view_m", {-4.0, 20.0}},
      {"groups", {group_flat, group_hills}},
      {"transitions", {{{"name", "plain-to-hills"}, {"near", {"plain"}}, {"far", {"hills"}}}}},
      {"forest",
       {{"trees", 5}, {"max_depth", 4}, {"regression_trees", 2}, {"regression_max_depth", 3}}}};
  std::ofstream(dir / "spec.json") << spec.dump();
  const std::string env = "ROVER_CACHE_DIR=" + (dir / "terrain-cache").string();
  const Run train = Rover("classifier train --spec " + (dir / "spec.json").string() + " --out " +
                              (dir / "model").string(),
                          dir, env);
  REQUIRE_MESSAGE(train.exit_code == 0, train.err);
  // 4 one-class and 2 transition scenes of 2 views each (a view with no ground is dropped)
  CHECK(train.out.find("from 6 scenes") != std::string::npos);
  const json meta = json::parse(Slurp(dir / "model" / "model.json"));
  CHECK(meta.dump().find("plain-to-hills") != std::string::npos);

  const Run eval =
      Rover("classifier eval --no-presets --spec " + (dir / "spec.json").string() + " --model " +
                (dir / "model").string() + " --out " + (dir / "eval").string(),
            dir, env);
  REQUIRE_MESSAGE(eval.exit_code == 0, eval.err);
  const json e = json::parse(Slurp(dir / "eval" / "eval.json"));
  const json& kinds = e["held_out"]["accuracy_per_kind"];
  REQUIRE(kinds.contains("one-class"));
  REQUIRE(kinds.contains("transition"));
  CHECK(kinds["one-class"]["images"].get<int>() + kinds["transition"]["images"].get<int>() ==
        e["held_out"]["images"].get<int>());
  CHECK(kinds["transition"]["images"].get<int>() <= 4);
  CHECK(kinds["transition"]["images"].get<int>() >= 1);
  CHECK(e["held_out"]["accuracy_per_group"].contains("plain-to-hills"));
  CHECK(Slurp(dir / "eval" / "report.md").find("transition views") != std::string::npos);
  fs::remove_all(dir);
}
