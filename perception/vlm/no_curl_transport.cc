// Built instead of curl_transport.cc when -DROVER_WITH_CURL=OFF: the VLM classifier still parses,
// caches and replays, but cannot reach a server.
#include <stdexcept>

#include "perception/vlm/http_transport.h"

namespace rover::perception {

bool HasHttpTransport() { return false; }

std::unique_ptr<HttpTransport> MakeHttpTransport() {
  throw std::runtime_error(
      "this build has no HTTP transport for the VLM (configured with -DROVER_WITH_CURL=OFF); "
      "rebuild with libcurl or use a replay-only cache");
}

}  // namespace rover::perception
