// Pair lists made from a folder of images instead of a pairs file (`oanet match --images DIR
// --exhaustive` or `--sequential K`): the image files of the folder sorted by name (byte order),
// so that a list is the same on every machine.
#pragma once
#include <string>
#include <vector>

#include "host/data/pairs_file.h"

namespace oanet {

// The names (not paths) of the image files directly in |folder|: extensions OpenCV decodes
// (.jpg .jpeg .png .tif .tiff .bmp .webp .ppm .pgm .pnm, any case), sorted. An oanet::Error
// naming |folder| when it cannot be listed or holds fewer than 2 images.
std::vector<std::string> list_images(const std::string& folder);

// Every pair i < j of |names|, i-major: n (n − 1) / 2 pairs.
std::vector<PairEntry> exhaustive_pairs(const std::vector<std::string>& names);

// Each image with its next |k| (k ≥ 1) in name order: i with i + 1 … i + k.
std::vector<PairEntry> sequential_pairs(const std::vector<std::string>& names, int k);

}  // namespace oanet
