#pragma once
/// Exact Euclidean distance transform of a binary grid (Felzenszwalb & Huttenlocher, "Distance
/// Transforms of Sampled Functions", Theory of Computing 8, 2012): two passes of the 1-D lower
/// envelope of parabolas, O(cells).
#include <vector>

namespace rover::nav {

/// Squared distance, in cells², from each cell centre to the nearest cell centre where
/// `is_source` is true; +infinity everywhere when there is no source.
/// Row-major like GridMap: index = iy·size_x + ix. @pre is_source.size() == size_x·size_y.
std::vector<float> SquaredDistanceTransform(const std::vector<bool>& is_source, int size_x,
                                            int size_y);

}  // namespace rover::nav
