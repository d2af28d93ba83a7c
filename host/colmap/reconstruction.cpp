#include "host/colmap/reconstruction.h"

#include <filesystem>

#include "host/colmap/model_records.h"
#include "host/core/error.h"

namespace oanet {
namespace {

namespace files = colmap_files;

// Which of |names| are missing from |dir|, joined with ", ".
std::string missing_files(const std::filesystem::path& dir,
                          const std::array<const char*, 3>& names) {
  std::string missing;
  for (const char* n : names)
    if (!std::filesystem::is_regular_file(dir / n))
      missing += (missing.empty() ? "" : ", ") + std::string(n);
  return missing;
}

// Every 2-D point's 3-D point exists, and every track element names an image and a 2-D point
// of it that points back to the track's point.
void check_references(const files::ParsedModel& parsed, const std::array<const char*, 3>& names) {
  const Reconstruction& m = parsed.model;
  for (const auto& [id, image] : m.images)
    for (std::size_t k = 0; k < image.point3D_ids.size(); ++k) {
      const std::int64_t p = image.point3D_ids[k];
      OANET_CHECK(p == kNoPoint3D || m.points.count(static_cast<std::uint64_t>(p)) == 1,
                  parsed.image_where.at(id), ": field POINT3D_ID: point2D ", k, " of image ", id,
                  " (", image.name, ") references point3D ", p, ", which ", names[2],
                  " does not list");
    }
  for (const auto& [id, point] : m.points)
    for (std::size_t k = 0; k < point.track.size(); ++k) {
      const TrackElement& e = point.track[k];
      const std::string& where = parsed.point_where.at(id);
      const auto image = m.images.find(e.image_id);
      OANET_CHECK(image != m.images.end(), where, ": field TRACK[", k, "] IMAGE_ID: point3D ", id,
                  " is seen in image ", e.image_id, ", which ", names[1], " does not list");
      const ColmapImage& im = image->second;
      OANET_CHECK(e.point2D_index < im.points2D.size(), where, ": field TRACK[", k,
                  "] POINT2D_IDX: point3D ", id, " is seen at point2D ", e.point2D_index,
                  " of image ", e.image_id, " (", im.name, "), which has ", im.points2D.size(),
                  " points2D");
      const std::int64_t back = im.point3D_ids[e.point2D_index];
      OANET_CHECK(back == static_cast<std::int64_t>(id), where, ": field TRACK[", k, "]: point3D ",
                  id, " is seen at point2D ", e.point2D_index, " of image ", e.image_id, " (",
                  im.name, "), but that point2D references point3D ", back,
                  " (an inconsistent model: re-export it with colmap model_converter)");
    }
}

}  // namespace

Reconstruction read_reconstruction(const std::string& folder) {
  const std::filesystem::path dir(folder);
  OANET_CHECK(std::filesystem::is_directory(dir), "the COLMAP model folder '", folder,
              "' does not exist or is not a folder");
  const std::string missing_binary = missing_files(dir, files::kBinaryFiles);
  const std::string missing_text = missing_files(dir, files::kTextFiles);
  const bool binary = missing_binary.empty();
  if (!binary && !missing_text.empty()) {
    std::string hint;
    if (std::filesystem::is_directory(dir / "0"))
      hint = "; it has a subfolder 0: pass the mapper's model folder itself, e.g. " +
             (dir / "0").string();
    throw Error("'" + folder + "' holds no complete COLMAP model: the binary one lacks " +
                missing_binary + ", the text one lacks " + missing_text + hint);
  }
  const auto& names = binary ? files::kBinaryFiles : files::kTextFiles;
  files::ParsedModel parsed =
      binary ? files::read_binary_model(folder) : files::read_text_model(folder);
  check_references(parsed, names);
  OANET_CHECK(!parsed.model.images.empty(), folder, ": the model has no registered images");
  parsed.model.source = folder + (binary ? " (binary)" : " (text)");
  return std::move(parsed.model);
}

const Camera& camera_of(const Reconstruction& model, const ColmapImage& image) {
  return model.cameras.at(image.camera_id);
}

RelativePose relative_pose(const ColmapImage& image0, const ColmapImage& image1) {
  const Eigen::Matrix3d R = image1.R * image0.R.transpose();
  return {R, image1.t - R * image0.t};
}

}  // namespace oanet
