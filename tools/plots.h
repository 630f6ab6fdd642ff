#pragma once
/// Report plots drawn with OpenCV imgproc into RGB images (tools/image_io.h writes them as PNG).
/// Mode colours everywhere: efficient green, safe orange, conservative red, unknown grey.
#include <array>
#include <string>
#include <vector>

#include "tools/image_io.h"
#include "tools/report.h"

namespace rover::tools {

/// RGB colour of a mode index (0 efficient, 1 safe, 2 conservative, anything else unknown).
std::array<std::uint8_t, 3> ModeColour(int mode);

/// The path x/y (true pose) on a plain background, each segment coloured by the mode driving it,
/// start and end marked, equal axis scales, a metric scale bar and a legend.
/// @pre the trajectory has at least one row.
Image8 PlotTrajectory(const Trajectory& trajectory, const std::string& title);

/// Three stacked panels over time: speed (m/s), power (W) and the mode as a coloured band.
/// @pre the trajectory has at least one row.
Image8 PlotTimeSeries(const Trajectory& trajectory, const std::string& title);

/// One bar per group in each of three panels (time s, distance m, energy Wh), each bar stacked by
/// the modes' shares.
struct BarGroup {
  std::string label;
  SplitMeans means;
};
Image8 PlotModeBars(const std::vector<BarGroup>& groups, const std::string& title);

}  // namespace rover::tools
