// The camera in a build without OSMesa (-DROVER_WITH_OSMESA=OFF): every request fails clearly.
#include <stdexcept>

#include "sim/render/camera.h"

namespace rover::sim {

const bool kHasOsmesa = false;

std::unique_ptr<Renderer> MakeRenderer(const TerrainModel&, const RenderSettings& settings) {
  settings.Validate();
  throw std::runtime_error(
      "camera: this build of rovernav has no renderer (configured with -DROVER_WITH_OSMESA=OFF); "
      "rebuild with -DROVER_WITH_OSMESA=ON and libosmesa6-dev installed");
}

}  // namespace rover::sim
