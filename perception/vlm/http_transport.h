#pragma once
/// A minimal HTTP POST interface for the VLM client, so that the classifier's retry policy is
/// plain code and the transport (libcurl, or the stub when built without it) is swappable.
/// The transport never logs: request headers (which carry the API key) go only to the wire.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rover::perception {

struct HttpRequest {
  std::string url;
  std::vector<std::string> headers;  ///< "Name: value" lines; may carry Authorization
  std::string body;
  double connect_timeout_s{5.0};
  double total_timeout_s{60.0};
  std::int64_t max_response_bytes{1 << 20};  ///< a longer body ends the transfer (kTooLarge)
};

/// How the exchange ended at the transport level (an HTTP error status is still kOk here).
enum class HttpOutcome {
  kOk,             ///< a complete HTTP response arrived (any status code)
  kTimeout,        ///< connect or total timeout
  kConnectFailed,  ///< refused, unreachable, DNS failure
  kTooLarge,       ///< the body exceeded max_response_bytes
  kTlsError,       ///< certificate or handshake failure (verification is always on)
  kError,          ///< anything else (malformed response, send failure, …)
};

struct HttpResponse {
  HttpOutcome outcome{HttpOutcome::kError};
  long status{0};  ///< HTTP status code when outcome is kOk
  std::string body;
  std::optional<double> retry_after_s;  ///< Retry-After header (seconds or HTTP date), if any
  std::string error;                    ///< transport error text (never contains headers)
};

class HttpTransport {
 public:
  virtual ~HttpTransport() = default;
  /// One attempt; never throws for network conditions (they are outcomes).
  virtual HttpResponse Post(const HttpRequest& request) = 0;
};

/// True when this build has a real transport (libcurl).
bool HasHttpTransport();

/// The libcurl transport: TLS verification on, only http/https, no redirects, an empty
/// "Expect:" header (servers that ignore 100-continue otherwise stall large bodies).
/// @throws std::runtime_error when built without libcurl (-DROVER_WITH_CURL=OFF).
std::unique_ptr<HttpTransport> MakeHttpTransport();

}  // namespace rover::perception
