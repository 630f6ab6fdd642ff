// The VLM client against a loopback HTTP server started by the test (cpp-httplib on 127.0.0.1,
// an ephemeral port). The server checks the shape of every request and injects the faults a
// real endpoint produces. Only loopback addresses are ever used.
#include <arpa/inet.h>
#include <doctest/doctest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "perception/vlm/vlm_classifier.h"
#include "perception/vlm/vlm_request.h"

namespace rover::perception {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kKey = "sk-test-0123456789-do-not-leak";

struct Seen {
  json body;
  std::string authorization;
  bool has_expect{false};
  std::string content_type;
};

/// A chat-completions endpoint on 127.0.0.1. `reply` decides each answer from the request
/// index (0-based) and the parsed body.
class LoopbackServer {
 public:
  using Reply = std::function<void(int index, const json& body, httplib::Response& res)>;

  explicit LoopbackServer(Reply reply) : reply_(std::move(reply)) {
    server_.Post("/v1/chat/completions",
                 [this](const httplib::Request& req, httplib::Response& res) {
                   Seen seen;
                   seen.authorization = req.get_header_value("Authorization");
                   seen.has_expect = req.has_header("Expect");
                   seen.content_type = req.get_header_value("Content-Type");
                   try {
                     seen.body = json::parse(req.body);
                   } catch (const json::parse_error&) {
                     seen.body = nullptr;
                   }
                   int index = 0;
                   {
                     std::lock_guard<std::mutex> lock(mutex_);
                     index = static_cast<int>(seen_.size());
                     seen_.push_back(seen);
                   }
                   reply_(index, seen.body, res);
                 });
    port_ = server_.bind_to_any_port("127.0.0.1");
    REQUIRE(port_ > 0);
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    // stop() before the accept loop runs would be lost: wait until it does
    while (!server_.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~LoopbackServer() {
    Release();
    server_.stop();
    thread_.join();
  }

  std::string base_url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  std::vector<Seen> seen() {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_;
  }
  /// Blocks the calling handler until Release() or `limit` passes (a stalled server).
  void Stall(std::chrono::milliseconds limit) {
    std::unique_lock<std::mutex> lock(stall_mutex_);
    stall_cv_.wait_for(lock, limit, [this] { return released_; });
  }
  void Release() {
    {
      std::lock_guard<std::mutex> lock(stall_mutex_);
      released_ = true;
    }
    stall_cv_.notify_all();
  }

 private:
  Reply reply_;
  httplib::Server server_;
  int port_{0};
  std::thread thread_;
  std::mutex mutex_;
  std::vector<Seen> seen_;
  std::mutex stall_mutex_;
  std::condition_variable stall_cv_;
  bool released_{false};
};

std::string Completion(const std::string& content) {
  return json{{"id", "chatcmpl-test"},
              {"object", "chat.completion"},
              {"choices",
               {{{"index", 0},
                 {"message", {{"role", "assistant"}, {"content", content}}},
                 {"finish_reason", "stop"}}}}}
      .dump();
}

const std::string kGoodContent =
    R"({"terrain":"rocky","rock_complexity":0.62,"slope_complexity":0.21,"rationale":"boulders"})";

void AnswerGood(httplib::Response& res) {
  res.status = 200;
  res.set_content(Completion(kGoodContent), "application/json");
}

VlmConfig FastConfig(const std::string& base_url) {
  VlmConfig c;
  c.base_url = base_url;
  c.model = "test-vlm";
  c.connect_timeout_s = 0.5;
  c.total_timeout_s = 2.0;
  c.max_retries = 2;
  c.backoff_initial_s = 0.01;
  c.backoff_max_s = 0.05;
  return c;
}

RgbImage TestImage() {
  RgbImage img;
  img.width = 64;
  img.height = 48;
  img.data.resize(64 * 48 * 3);
  for (int i = 0; i < 64 * 48; ++i) {
    img.data[3 * i] = static_cast<std::uint8_t>(i % 251);
    img.data[3 * i + 1] = static_cast<std::uint8_t>((i / 64) * 5);
    img.data[3 * i + 2] = 90;
  }
  return img;
}

struct SleepLog {
  std::vector<double> delays;
  VlmClassifier::SleepFn fn() {
    return [this](double s) { delays.push_back(s); };
  }
};

VlmClassifier MakeClassifier(const VlmConfig& config, SleepLog* log) {
  return VlmClassifier(config, Prompt{"system text", "user text"}, kKey, MakeHttpTransport(),
                       log ? log->fn() : VlmClassifier::SleepFn{});
}

ClassifierError Failure(const ClassifierResult& r) {
  REQUIRE_FALSE(Ok(r));
  return std::get<ClassifierError>(r);
}

std::vector<std::uint8_t> DecodeBase64(const std::string& s) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<std::uint8_t> out;
  int bits = 0, acc = 0;
  for (char c : s) {
    const int v = value(c);
    if (v < 0) continue;
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

TEST_CASE("The request is an OpenAI-compatible chat completion with the image and a JSON schema") {
  LoopbackServer server([](int, const json&, httplib::Response& res) { AnswerGood(res); });
  auto vlm = MakeClassifier(FastConfig(server.base_url()), nullptr);
  const auto result = vlm.Classify(TestImage());
  REQUIRE(Ok(result));
  const auto& a = std::get<TerrainAssessment>(result);
  CHECK(a.terrain == nav::TerrainClass::kRocky);
  CHECK(a.rock_complexity == doctest::Approx(0.62).epsilon(1e-12));
  CHECK(a.source == "vlm:test-vlm");
  CHECK(vlm.last_call().attempts == 1);

  const auto seen = server.seen();
  REQUIRE(seen.size() == 1);
  const json& body = seen[0].body;
  REQUIRE(body.is_object());
  CHECK(seen[0].authorization == std::string("Bearer ") + kKey);
  CHECK_FALSE(seen[0].has_expect);
  CHECK(seen[0].content_type == "application/json");
  CHECK(body["model"] == "test-vlm");
  CHECK(body["temperature"] == 0);
  CHECK(body["max_tokens"] == 400);
  REQUIRE(body["messages"].size() == 2);
  CHECK(body["messages"][0]["role"] == "system");
  CHECK(body["messages"][0]["content"] == "system text");
  const json& parts = body["messages"][1]["content"];
  CHECK(body["messages"][1]["role"] == "user");
  REQUIRE(parts.size() == 2);
  CHECK(parts[0]["type"] == "text");
  CHECK(parts[0]["text"] == "user text");
  CHECK(parts[1]["type"] == "image_url");
  const std::string url = parts[1]["image_url"]["url"];
  const std::string prefix = "data:image/jpeg;base64,";
  REQUIRE(url.rfind(prefix, 0) == 0);
  const auto jpeg = DecodeBase64(url.substr(prefix.size()));
  REQUIRE(jpeg.size() > 4);
  CHECK(jpeg[0] == 0xFF);  // JPEG SOI marker
  CHECK(jpeg[1] == 0xD8);
  CHECK(body["response_format"]["type"] == "json_schema");
  const json& schema = body["response_format"]["json_schema"]["schema"];
  CHECK(schema["properties"]["terrain"]["enum"] == json({"flat", "rocky", "challenging"}));
  CHECK(schema["properties"]["rock_complexity"]["maximum"] == 1);
  CHECK(schema["required"].size() == 4);
}

TEST_CASE("A 429 with Retry-After is retried after at least the time the server asked for") {
  LoopbackServer server([](int i, const json&, httplib::Response& res) {
    if (i == 0) {
      res.status = 429;
      res.set_header("Retry-After", "1");
      res.set_content(R"({"error":{"message":"rate limited"}})", "application/json");
    } else {
      AnswerGood(res);
    }
  });
  SleepLog log;
  auto vlm = MakeClassifier(FastConfig(server.base_url()), &log);
  CHECK(Ok(vlm.Classify(TestImage())));
  CHECK(vlm.last_call().attempts == 2);
  REQUIRE(log.delays.size() == 1);
  CHECK(log.delays[0] == doctest::Approx(1.0).epsilon(1e-9));  // backoff alone would be ≤ 0.01 s
}

TEST_CASE(
    "A 500 is retried with exponential backoff and jitter, then reported after the last try") {
  LoopbackServer server([](int, const json&, httplib::Response& res) {
    res.status = 500;
    res.set_content("internal error", "text/plain");
  });
  VlmConfig c = FastConfig(server.base_url());
  c.backoff_initial_s = 0.1;
  c.backoff_max_s = 10.0;
  c.max_retries = 3;
  SleepLog log;
  auto vlm = MakeClassifier(c, &log);
  const auto e = Failure(vlm.Classify(TestImage()));
  CHECK(e.status == ClassifierStatus::kTransportError);
  CHECK(e.reason.find("HTTP 500") != std::string::npos);
  CHECK(e.reason.find("4 attempts") != std::string::npos);
  CHECK(server.seen().size() == 4);
  REQUIRE(log.delays.size() == 3);
  for (int k = 0; k < 3; ++k) {
    const double nominal = 0.1 * (1 << k);
    CHECK(log.delays[k] >= 0.5 * nominal - 1e-12);
    CHECK(log.delays[k] <= nominal + 1e-12);
  }
}

TEST_CASE("A Retry-After longer than max_retry_after_s waits the cap, not the server's time") {
  LoopbackServer server([](int i, const json&, httplib::Response& res) {
    if (i == 0) {
      res.status = 429;
      res.set_header("Retry-After", "3600");
      res.set_content("slow down", "text/plain");
    } else {
      AnswerGood(res);
    }
  });
  VlmConfig c = FastConfig(server.base_url());
  c.max_retry_after_s = 0.25;
  SleepLog log;
  auto vlm = MakeClassifier(c, &log);
  CHECK(Ok(vlm.Classify(TestImage())));
  REQUIRE(log.delays.size() == 1);
  CHECK(log.delays[0] == doctest::Approx(0.25).epsilon(1e-9));
}

TEST_CASE("A 500 followed by a good answer succeeds on the retry") {
  LoopbackServer server([](int i, const json&, httplib::Response& res) {
    if (i == 0) {
      res.status = 503;
      res.set_content("busy", "text/plain");
    } else {
      AnswerGood(res);
    }
  });
  auto vlm = MakeClassifier(FastConfig(server.base_url()), nullptr);
  CHECK(Ok(vlm.Classify(TestImage())));
  CHECK(vlm.last_call().attempts == 2);
}

TEST_CASE("A stalled server ends in a timeout within the configured time") {
  LoopbackServer* self = nullptr;
  LoopbackServer server([&self](int, const json&, httplib::Response& res) {
    self->Stall(std::chrono::milliseconds(3000));
    AnswerGood(res);
  });
  self = &server;
  VlmConfig c = FastConfig(server.base_url());
  c.total_timeout_s = 0.3;
  c.max_retries = 1;
  auto vlm = MakeClassifier(c, nullptr);
  const auto t0 = Clock::now();
  const auto e = Failure(vlm.Classify(TestImage()));
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  CHECK(e.status == ClassifierStatus::kTimeout);
  CHECK(vlm.last_call().attempts == 2);
  CHECK(elapsed >= 0.55);
  CHECK(elapsed < 1.5);
  server.Release();
}

TEST_CASE("A stalled first attempt times out and the retry's answer is used") {
  LoopbackServer* self = nullptr;
  LoopbackServer server([&self](int i, const json&, httplib::Response& res) {
    if (i == 0) self->Stall(std::chrono::milliseconds(2000));
    AnswerGood(res);
  });
  self = &server;
  VlmConfig c = FastConfig(server.base_url());
  c.total_timeout_s = 0.3;
  c.max_retries = 1;
  SleepLog log;
  auto vlm = MakeClassifier(c, &log);
  const auto r = vlm.Classify(TestImage());
  REQUIRE(Ok(r));
  CHECK(std::get<TerrainAssessment>(r).terrain == nav::TerrainClass::kRocky);
  CHECK(vlm.last_call().attempts == 2);
  CHECK(log.delays.size() == 1);
  server.Release();
}

TEST_CASE("A refused connection is retried and then reported as a transport error") {
  // take an ephemeral loopback port without listening on it, then free it
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  socklen_t len = sizeof(addr);
  REQUIRE(::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0);
  const int port = ntohs(addr.sin_port);
  ::close(fd);
  REQUIRE(port > 0);
  SleepLog log;
  auto vlm = MakeClassifier(FastConfig("http://127.0.0.1:" + std::to_string(port) + "/v1"), &log);
  const auto e = Failure(vlm.Classify(TestImage()));
  CHECK(e.status == ClassifierStatus::kTransportError);
  CHECK(e.reason.find("connection failed") != std::string::npos);
  CHECK(vlm.last_call().attempts == 3);
  CHECK(log.delays.size() == 2);
}

TEST_CASE("Malformed JSON, a wrong class name and out-of-range scores are bad answers") {
  const std::vector<std::pair<std::string, std::string>> replies = {
      {"{not json at all", "not JSON"},
      {Completion("the terrain is rocky"), "not JSON"},
      {Completion(R"({"terrain":"gravel","rock_complexity":0.2,"slope_complexity":0.1})"),
       "gravel"},
      {Completion(R"({"terrain":"flat","rock_complexity":1.4,"slope_complexity":0.1})"),
       "rock_complexity"},
      {Completion(R"({"terrain":"flat","rock_complexity":0.1,"slope_complexity":-2})"),
       "slope_complexity"},
  };
  for (const auto& [reply, reason] : replies) {
    CAPTURE(reply);
    LoopbackServer server([reply = reply](int, const json&, httplib::Response& res) {
      res.status = 200;
      res.set_content(reply, "application/json");
    });
    auto vlm = MakeClassifier(FastConfig(server.base_url()), nullptr);
    const auto e = Failure(vlm.Classify(TestImage()));
    CHECK(e.status == ClassifierStatus::kBadAnswer);
    CHECK_MESSAGE(e.reason.find(reason) != std::string::npos, e.reason);
    CHECK(vlm.last_call().attempts == 1);  // a bad answer is not retried into a guess
  }
}

TEST_CASE("A fenced JSON answer is accepted") {
  LoopbackServer server([](int, const json&, httplib::Response& res) {
    res.status = 200;
    res.set_content(Completion("```json\n" + kGoodContent + "\n```"), "application/json");
  });
  auto vlm = MakeClassifier(FastConfig(server.base_url()), nullptr);
  const auto r = vlm.Classify(TestImage());
  REQUIRE(Ok(r));
  CHECK(std::get<TerrainAssessment>(r).slope_complexity == doctest::Approx(0.21).epsilon(1e-12));
}

TEST_CASE("An oversized body is cut off at the cap and reported") {
  LoopbackServer server([](int, const json&, httplib::Response& res) {
    res.status = 200;
    res.set_content(Completion(std::string(512 * 1024, 'x')), "application/json");
  });
  VlmConfig c = FastConfig(server.base_url());
  c.max_response_bytes = 64 * 1024;
  auto vlm = MakeClassifier(c, nullptr);
  const auto e = Failure(vlm.Classify(TestImage()));
  CHECK(e.status == ClassifierStatus::kTransportError);
  CHECK(e.reason.find("larger than max_response_bytes") != std::string::npos);
  CHECK(vlm.last_call().attempts == 1);
}

TEST_CASE("A server that rejects json_schema gets json_object instead, from then on") {
  LoopbackServer server([](int, const json& body, httplib::Response& res) {
    if (body["response_format"]["type"] == "json_schema") {
      res.status = 400;
      res.set_content(R"({"error":{"message":"response_format json_schema is not supported"}})",
                      "application/json");
    } else {
      AnswerGood(res);
    }
  });
  auto vlm = MakeClassifier(FastConfig(server.base_url()), nullptr);
  CHECK(Ok(vlm.Classify(TestImage())));
  CHECK(vlm.current_format() == VlmResponseFormat::kJsonObject);
  CHECK(Ok(vlm.Classify(TestImage())));
  const auto seen = server.seen();
  REQUIRE(seen.size() == 3);
  CHECK(seen[0].body["response_format"]["type"] == "json_schema");
  CHECK(seen[1].body["response_format"]["type"] == "json_object");
  CHECK(seen[2].body["response_format"]["type"] == "json_object");
}

TEST_CASE("A refusal from the server is an error, not a class") {
  LoopbackServer server([](int, const json&, httplib::Response& res) {
    res.status = 200;
    res.set_content(Completion("I'm sorry, but I can't analyse this image."), "application/json");
  });
  auto vlm = MakeClassifier(FastConfig(server.base_url()), nullptr);
  CHECK(Failure(vlm.Classify(TestImage())).status == ClassifierStatus::kRefused);
}

TEST_CASE("The API key never appears in a reason, even when the server echoes it back") {
  LoopbackServer server([](int, const json&, httplib::Response& res) {
    res.status = 401;
    res.set_content(R"({"error":{"message":"invalid key: Bearer )" + std::string(kKey) + "\"}}",
                    "application/json");
  });
  auto vlm = MakeClassifier(FastConfig(server.base_url()), nullptr);
  const auto e = Failure(vlm.Classify(TestImage()));
  CHECK(e.status == ClassifierStatus::kTransportError);
  CHECK(e.reason.find("HTTP 401") != std::string::npos);
  CHECK(e.reason.find(kKey) == std::string::npos);
  CHECK(e.reason.find("[redacted]") != std::string::npos);
  CHECK(server.seen().size() == 1);  // 401 is not retried
}

TEST_CASE(
    "A model that echoes the key in its answer leaks it neither to the result nor the cache") {
  const auto dir =
      std::filesystem::temp_directory_path() / ("rover_vlm_echo_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  LoopbackServer server([](int, const json&, httplib::Response& res) {
    res.status = 200;
    res.set_content(Completion(R"({"terrain":"flat","rock_complexity":0.1,"slope_complexity":0.1,)"
                               R"("rationale":"your key is )" +
                               std::string(kKey) + "\"}"),
                    "application/json");
  });
  VlmConfig c = FastConfig(server.base_url());
  c.cache_mode = VlmCacheMode::kReadWrite;
  c.cache_dir = dir.string();
  auto vlm = MakeClassifier(c, nullptr);
  const auto r = vlm.Classify(TestImage());
  REQUIRE(Ok(r));
  CHECK(std::get<TerrainAssessment>(r).rationale.find(kKey) == std::string::npos);
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path());
    std::stringstream ss;
    ss << in.rdbuf();
    CHECK(ss.str().find(kKey) == std::string::npos);
    CHECK(ss.str().find("[redacted]") != std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("A read-write cache answers a repeat offline, replay reproduces it, a miss is an error") {
  const auto dir =
      std::filesystem::temp_directory_path() / ("rover_vlm_replay_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::string base_url;
  TerrainAssessment first;
  {
    LoopbackServer server([](int, const json&, httplib::Response& res) { AnswerGood(res); });
    base_url = server.base_url();
    VlmConfig c = FastConfig(base_url);
    c.cache_mode = VlmCacheMode::kReadWrite;
    c.cache_dir = dir.string();
    auto vlm = MakeClassifier(c, nullptr);
    const auto r = vlm.Classify(TestImage());
    REQUIRE(Ok(r));
    first = std::get<TerrainAssessment>(r);
    CHECK_FALSE(vlm.last_call().cache_hit);
    REQUIRE(Ok(vlm.Classify(TestImage())));
    CHECK(vlm.last_call().cache_hit);
    CHECK(server.seen().size() == 1);
  }
  // the server is gone: replay-only still answers, identically
  VlmConfig c = FastConfig(base_url);
  c.cache_mode = VlmCacheMode::kReplayOnly;
  c.cache_dir = dir.string();
  auto replay = MakeClassifier(c, nullptr);
  const auto r = replay.Classify(TestImage());
  REQUIRE(Ok(r));
  const auto& again = std::get<TerrainAssessment>(r);
  CHECK(again.terrain == first.terrain);
  CHECK(again.rock_complexity == first.rock_complexity);
  CHECK(again.slope_complexity == first.slope_complexity);
  CHECK(again.rationale == first.rationale);
  CHECK(replay.last_call().attempts == 0);
  // another image is a miss, and replay-only says so without touching the network
  RgbImage other = TestImage();
  other.data[0] ^= 0xFF;
  other.data[100] ^= 0xFF;
  const auto miss = Failure(replay.Classify(other));
  CHECK(miss.status == ClassifierStatus::kCacheMiss);
  CHECK(replay.last_call().attempts == 0);
  // no cache file holds the key
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path());
    std::stringstream ss;
    ss << in.rdbuf();
    CHECK(ss.str().find(kKey) == std::string::npos);
    CHECK(ss.str().find("rocky") != std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("An invalid image is reported as no data before anything is sent") {
  LoopbackServer server([](int, const json&, httplib::Response& res) { AnswerGood(res); });
  auto vlm = MakeClassifier(FastConfig(server.base_url()), nullptr);
  RgbImage broken = TestImage();
  broken.data.resize(10);
  CHECK(Failure(vlm.Classify(broken)).status == ClassifierStatus::kNoData);
  CHECK(server.seen().empty());
}

TEST_CASE("A large image is shrunk to the configured size before it is sent") {
  RgbImage big;
  big.width = 1280;
  big.height = 960;
  big.data.assign(1280 * 960 * 3, 128);
  const auto jpeg = EncodeJpegForVlm(big, 640, 480, 85);
  // JPEG SOF0 carries the height and width
  bool found = false;
  for (std::size_t i = 0; i + 8 < jpeg.size(); ++i) {
    if (jpeg[i] == 0xFF && (jpeg[i + 1] == 0xC0 || jpeg[i + 1] == 0xC2)) {
      CHECK(((jpeg[i + 5] << 8) | jpeg[i + 6]) == 480);
      CHECK(((jpeg[i + 7] << 8) | jpeg[i + 8]) == 640);
      found = true;
      break;
    }
  }
  CHECK(found);
}

}  // namespace
}  // namespace rover::perception
