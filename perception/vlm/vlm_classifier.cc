#include "perception/vlm/vlm_classifier.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

#include "perception/vlm/vlm_answer.h"
#include "perception/vlm/vlm_request.h"

namespace rover::perception {

namespace {

using Clock = std::chrono::steady_clock;

std::string Snippet(const std::string& s, std::size_t n = 160) {
  std::string out = s.substr(0, n);
  for (char& c : out)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return s.size() > n ? out + "…" : out;
}

const char* OutcomeName(HttpOutcome o) {
  switch (o) {
    case HttpOutcome::kOk:
      return "ok";
    case HttpOutcome::kTimeout:
      return "timeout";
    case HttpOutcome::kConnectFailed:
      return "connection failed";
    case HttpOutcome::kTooLarge:
      return "response too large";
    case HttpOutcome::kTlsError:
      return "TLS error";
    case HttpOutcome::kError:
      return "transport error";
  }
  return "?";
}

void RealSleep(double seconds) {
  if (seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

}  // namespace

std::vector<std::uint8_t> EncodeJpegForVlm(const RgbImage& image, int max_width, int max_height,
                                           int quality) {
  if (!image.valid())
    throw std::invalid_argument("image: not a valid RGB image: " + image.Describe());
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  // shrink to fit, never enlarge
  const double scale = std::min({1.0, static_cast<double>(max_width) / image.width,
                                 static_cast<double>(max_height) / image.height});
  if (scale < 1.0) {
    cv::Mat small;
    cv::resize(bgr, small,
               cv::Size(std::max(1, static_cast<int>(std::lround(image.width * scale))),
                        std::max(1, static_cast<int>(std::lround(image.height * scale)))),
               0, 0, cv::INTER_AREA);
    bgr = small;
  }
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality});
  return jpeg;
}

VlmClassifier::VlmClassifier(VlmConfig config, Prompt prompt, std::string api_key,
                             std::unique_ptr<HttpTransport> transport, SleepFn sleep)
    : config_(std::move(config)),
      prompt_(std::move(prompt)),
      api_key_(std::move(api_key)),
      transport_(std::move(transport)),
      sleep_(sleep ? std::move(sleep) : SleepFn(RealSleep)),
      cache_(config_.cache_dir, config_.cache_mode),
      format_(config_.response_format),
      rng_(config_.jitter_seed) {
  config_.Validate();
  if (!transport_ && config_.cache_mode != VlmCacheMode::kReplayOnly)
    throw std::invalid_argument(
        "VlmClassifier: no HTTP transport (only replay-only works without)");
}

std::string VlmClassifier::Scrub(std::string text) const {
  // a server may echo the request headers back; the key must never leave through a reason
  if (api_key_.empty()) return text;
  for (std::size_t pos = text.find(api_key_); pos != std::string::npos;
       pos = text.find(api_key_, pos))
    text.replace(pos, api_key_.size(), "[redacted]");
  return text;
}

ClassifierError VlmClassifier::Error(ClassifierStatus status, const std::string& reason) const {
  return ClassifierError{status, Scrub(reason)};
}

ClassifierResult VlmClassifier::Classify(const RgbImage& image) {
  last_call_ = {};
  if (!image.valid())
    return Error(ClassifierStatus::kNoData, "not a valid RGB image: " + image.Describe());
  return ClassifyJpeg(EncodeJpegForVlm(image, config_.image_max_width, config_.image_max_height,
                                       config_.jpeg_quality));
}

ClassifierResult VlmClassifier::ClassifyJpeg(const std::vector<std::uint8_t>& jpeg) {
  const auto start = Clock::now();
  last_call_ = {};
  ClassifierResult result = Ask(jpeg);
  last_call_.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (auto* e = std::get_if<ClassifierError>(&result)) e->reason = Scrub(e->reason);
  if (auto* a = std::get_if<TerrainAssessment>(&result)) a->rationale = Scrub(a->rationale);
  return result;
}

ClassifierResult VlmClassifier::Ask(const std::vector<std::uint8_t>& jpeg) {
  if (jpeg.empty()) return Error(ClassifierStatus::kNoData, "empty image");
  // the cache answers first (and alone, in replay-only mode)
  const std::string key = VlmCacheKey(config_.base_url, config_.model, prompt_, jpeg);
  last_call_.cache_key = key;
  if (const auto hit = cache_.Lookup(key)) {
    last_call_.cache_hit = true;
    return ParseAssessmentContent(*hit, source());
  }
  if (config_.cache_mode == VlmCacheMode::kReplayOnly)
    return Error(ClassifierStatus::kCacheMiss,
                 "replay-only cache has no answer for key " + key + " in " + config_.cache_dir);

  // the request, sent with retries
  std::string url = config_.base_url;
  while (!url.empty() && url.back() == '/') url.pop_back();
  url += "/chat/completions";
  HttpRequest request;
  request.url = url;
  request.headers = {"Content-Type: application/json", "Accept: application/json", "Expect:"};
  if (!api_key_.empty()) request.headers.push_back("Authorization: Bearer " + api_key_);
  request.connect_timeout_s = config_.connect_timeout_s;
  request.total_timeout_s = config_.total_timeout_s;
  request.max_response_bytes = config_.max_response_bytes;

  std::uniform_real_distribution<double> jitter(0.5, 1.0);
  int retries_used = 0;
  std::string last_problem;
  ClassifierStatus last_status = ClassifierStatus::kTransportError;
  while (true) {
    request.body = BuildChatRequestBody(config_, prompt_, jpeg, format_);
    ++last_call_.attempts;
    const HttpResponse response = transport_->Post(request);

    bool retryable = false;
    std::optional<double> retry_after;
    if (response.outcome == HttpOutcome::kOk && response.status >= 200 && response.status < 300) {
      // an answer: keep its content (even a bad one, so a replay reproduces it), then parse it
      auto content = ExtractMessageContent(response.body);
      if (auto* e = std::get_if<ClassifierError>(&content)) return Error(e->status, e->reason);
      // a model that echoes the key must not write it into the cache either
      const std::string text = Scrub(std::get<std::string>(content));
      cache_.Store(key, config_.base_url, config_.model, text);
      return ParseAssessmentContent(text, source());
    }
    if (response.outcome == HttpOutcome::kOk) {
      const long code = response.status;
      last_problem = "HTTP " + std::to_string(code) + ": " + Snippet(response.body);
      last_status = ClassifierStatus::kTransportError;
      if ((code == 400 || code == 422) && format_ == VlmResponseFormat::kJsonSchema) {
        // the server does not take json_schema: fall back to JSON mode at once, for good
        format_ = VlmResponseFormat::kJsonObject;
        continue;
      }
      retryable = code == 429 || code >= 500;
      retry_after = response.retry_after_s;
    } else {
      last_problem = std::string(OutcomeName(response.outcome)) +
                     (response.error.empty() ? "" : ": " + response.error);
      last_status = response.outcome == HttpOutcome::kTimeout ? ClassifierStatus::kTimeout
                                                              : ClassifierStatus::kTransportError;
      retryable = response.outcome == HttpOutcome::kTimeout ||
                  response.outcome == HttpOutcome::kConnectFailed;
      if (response.outcome == HttpOutcome::kTooLarge)
        last_problem = "response larger than max_response_bytes (" +
                       std::to_string(config_.max_response_bytes) + ")";
    }
    if (!retryable || retries_used >= config_.max_retries) break;

    // exponential backoff with jitter, never shorter than the server's Retry-After
    double delay =
        std::min(config_.backoff_max_s, config_.backoff_initial_s * std::pow(2.0, retries_used)) *
        jitter(rng_);
    if (retry_after) delay = std::max(delay, std::min(*retry_after, config_.max_retry_after_s));
    last_call_.waited_s += delay;
    sleep_(delay);
    ++retries_used;
  }
  return Error(last_status, last_problem + " (after " + std::to_string(last_call_.attempts) +
                                " attempt" + (last_call_.attempts == 1 ? "" : "s") + " to " + url +
                                ")");
}

}  // namespace rover::perception
