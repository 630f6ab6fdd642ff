// The libcurl HTTP transport of the VLM client.
#include <curl/curl.h>

#include <algorithm>
#include <cctype>
#include <mutex>
#include <stdexcept>

#include "perception/vlm/http_transport.h"

namespace rover::perception {

namespace {

struct Sink {
  std::string body;
  std::int64_t limit{0};
  bool too_large{false};
  std::optional<double> retry_after_s;
};

std::size_t WriteBody(char* data, std::size_t size, std::size_t count, void* user) {
  auto* sink = static_cast<Sink*>(user);
  const std::size_t n = size * count;
  if (static_cast<std::int64_t>(sink->body.size() + n) > sink->limit) {
    sink->too_large = true;
    return 0;  // ends the transfer with CURLE_WRITE_ERROR
  }
  sink->body.append(data, n);
  return n;
}

// picks Retry-After out of the response headers: delta-seconds or an HTTP date
std::size_t ReadHeader(char* data, std::size_t size, std::size_t count, void* user) {
  auto* sink = static_cast<Sink*>(user);
  const std::size_t n = size * count;
  std::string line(data, n);
  const std::size_t colon = line.find(':');
  if (colon == std::string::npos) return n;
  std::string name = line.substr(0, colon);
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (name != "retry-after") return n;
  std::string value = line.substr(colon + 1);
  const auto b = value.find_first_not_of(" \t");
  const auto e = value.find_last_not_of(" \t\r\n");
  if (b == std::string::npos) return n;
  value = value.substr(b, e - b + 1);
  if (!value.empty() && std::all_of(value.begin(), value.end(),
                                    [](unsigned char c) { return std::isdigit(c) || c == '.'; })) {
    sink->retry_after_s = std::stod(value);
  } else {
    const time_t when = curl_getdate(value.c_str(), nullptr);
    if (when >= 0) sink->retry_after_s = std::max(0.0, static_cast<double>(when - time(nullptr)));
  }
  return n;
}

void GlobalInit() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

class CurlTransport final : public HttpTransport {
 public:
  CurlTransport() {
    GlobalInit();
    curl_ = curl_easy_init();
    if (curl_ == nullptr) throw std::runtime_error("libcurl: curl_easy_init failed");
  }
  ~CurlTransport() override { curl_easy_cleanup(curl_); }

  HttpResponse Post(const HttpRequest& request) override {
    CURL* c = curl_;
    curl_easy_reset(c);
    Sink sink;
    sink.limit = request.max_response_bytes;
    char error_buffer[CURL_ERROR_SIZE] = {0};

    curl_slist* headers = nullptr;
    for (const auto& h : request.headers) headers = curl_slist_append(headers, h.c_str());

    curl_easy_setopt(c, CURLOPT_URL, request.url.c_str());
    curl_easy_setopt(c, CURLOPT_POST, 1L);
    curl_easy_setopt(c, CURLOPT_POSTFIELDS, request.body.data());
    curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(request.body.size()));
    curl_easy_setopt(c, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT_MS,
                     static_cast<long>(request.connect_timeout_s * 1000.0));
    curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, static_cast<long>(request.total_timeout_s * 1000.0));
    curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(c, CURLOPT_SSL_VERIFYPEER, 1L);
    curl_easy_setopt(c, CURLOPT_SSL_VERIFYHOST, 2L);
    curl_easy_setopt(c, CURLOPT_FOLLOWLOCATION, 0L);
    curl_easy_setopt(c, CURLOPT_PROTOCOLS_STR, "http,https");
    curl_easy_setopt(c, CURLOPT_TCP_NODELAY, 1L);
    curl_easy_setopt(c, CURLOPT_MAXFILESIZE_LARGE,
                     static_cast<curl_off_t>(request.max_response_bytes));
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, WriteBody);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &sink);
    curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, ReadHeader);
    curl_easy_setopt(c, CURLOPT_HEADERDATA, &sink);
    curl_easy_setopt(c, CURLOPT_ERRORBUFFER, error_buffer);
    curl_easy_setopt(c, CURLOPT_USERAGENT, "rovernav-vlm/0.1");

    const CURLcode code = curl_easy_perform(c);
    curl_slist_free_all(headers);

    HttpResponse response;
    response.retry_after_s = sink.retry_after_s;
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &response.status);
    response.error = error_buffer[0] != '\0' ? error_buffer : curl_easy_strerror(code);
    switch (code) {
      case CURLE_OK:
        response.outcome = HttpOutcome::kOk;
        response.body = std::move(sink.body);
        response.error.clear();
        break;
      case CURLE_OPERATION_TIMEDOUT:
        response.outcome = HttpOutcome::kTimeout;
        break;
      case CURLE_COULDNT_CONNECT:
      case CURLE_COULDNT_RESOLVE_HOST:
      case CURLE_COULDNT_RESOLVE_PROXY:
        response.outcome = HttpOutcome::kConnectFailed;
        break;
      case CURLE_FILESIZE_EXCEEDED:
        response.outcome = HttpOutcome::kTooLarge;
        break;
      case CURLE_WRITE_ERROR:
        response.outcome = sink.too_large ? HttpOutcome::kTooLarge : HttpOutcome::kError;
        break;
      case CURLE_SSL_CONNECT_ERROR:
      case CURLE_PEER_FAILED_VERIFICATION:
      case CURLE_SSL_CERTPROBLEM:
      case CURLE_SSL_CIPHER:
      case CURLE_SSL_CACERT_BADFILE:
        response.outcome = HttpOutcome::kTlsError;
        break;
      default:
        response.outcome = HttpOutcome::kError;
        break;
    }
    return response;
  }

 private:
  CURL* curl_{nullptr};
};

}  // namespace

bool HasHttpTransport() { return true; }

std::unique_ptr<HttpTransport> MakeHttpTransport() { return std::make_unique<CurlTransport>(); }

}  // namespace rover::perception
