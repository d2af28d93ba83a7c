// Detecting features on a downscaled image under the pixel-centre convention of
// ../shared/data/README.md (pixel centres at integers, the top-left pixel's centre at (0, 0)):
// resizing by s maps a point u to s·(u + 0.5) − 0.5. Mapping the keypoints back to the original
// pixels and normalizing them by the original K is the same as normalizing the downscaled points
// by the README's rescaled K (fx' = s·fx, cx' = s·(cx + 0.5) − 0.5), and keeps every output in
// the original pixels.
#pragma once

namespace oanet {

// The factor that brings the longer side of a |width|×|height| image to at most |max_size|
// pixels: 1 when it already fits or |max_size| ≤ 0 (never upscales).
double downscale_factor(int width, int height, int max_size);

// A coordinate of the image resized by |s|, in the original image's pixels.
inline double unscale_coordinate(double u, double s) { return (u + 0.5) / s - 0.5; }

}  // namespace oanet
