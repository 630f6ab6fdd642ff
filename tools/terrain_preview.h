#pragma once
/// The overview image of a terrain (`rover terrain preview`): what a terrain author looks at.
/// A hillshade (sun from the north-west, 45° up) tinted by height, with rock footprints filled,
/// craters, pits and cracks outlined, zone rectangles labelled with name and class, start, goal,
/// waypoints and survey poses, a scale bar, a north arrow and a legend. North is up.
#include "sim/terrain/terrain_model.h"
#include "tools/image_io.h"

namespace rover::tools {

struct PreviewOptions {
  int max_long_side_px{2400};  ///< the map is downsampled to at most this many pixels
  int min_long_side_px{1200};  ///< small scenes are upsampled to at least this many (≤ max)
  /// Vertical exaggeration of the hillshade; 0 = automatic (relief made visible: the 90th
  /// percentile slope is shown as ~30°, within ×1 … ×20). The legend states the factor used.
  double vertical_exaggeration{0.0};
};

/// Renders the preview. The map keeps the scene's aspect ratio (square pixels); a title line
/// above and a legend below are added. @pre terrain.height_m has grid.num_cells() samples.
Image8 RenderTerrainPreview(const sim::TerrainModel& terrain, const PreviewOptions& options = {});

}  // namespace rover::tools
