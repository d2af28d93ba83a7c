// COLMAP models made in the test: cameras along a line looking at a wall of 3-D points, every
// point projected (with the camera's distortion) into every image that sees it, written in
// COLMAP's text or binary format exactly as COLMAP lays the files out.
#pragma once
#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "host/colmap/reconstruction.h"

namespace oanet::test {

// |images| cameras along a line, 2 units apart and each turned |step_deg| further about the
// vertical, looking at a wall of |points| random points (30×8×6 units, 7 to 13 units ahead),
// wider than one view, so that views further apart share fewer points. Cameras of |camera|
// (ids 1…). An image sees a point that projects inside it; tracks are every image that sees it.
inline Reconstruction synthetic_reconstruction(const Camera& camera, int images, double step_deg,
                                               int points, std::uint32_t seed = 7) {
  Reconstruction m;
  m.cameras[1] = camera;
  for (int i = 0; i < images; ++i) {
    ColmapImage im;
    im.id = static_cast<std::uint32_t>(i + 1);
    im.name = "view" + std::to_string(i) + ".png";
    im.camera_id = 1;
    const double offset = i - (images - 1) / 2.0;
    const double a = offset * step_deg * M_PI / 180;
    const Eigen::Vector3d centre(2 * offset, 0.3 * i, 0);
    // Looking along (sin a, 0, cos a), y down (world y), x = y × z.
    const Eigen::Vector3d z(std::sin(a), 0, std::cos(a));
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
    const Eigen::Vector3d y = z.cross(x);
    im.R.row(0) = x;
    im.R.row(1) = y;
    im.R.row(2) = z;
    im.t = -im.R * centre;
    m.images[im.id] = im;
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-15, 15), uy(-4, 4), uz(7, 13);
  const std::array<double, 9> K = intrinsics_matrix(camera);
  for (int p = 0; p < points; ++p) {
    const Eigen::Vector3d X(ux(rng), uy(rng), uz(rng));
    Point3D point;
    point.xyz = X;
    point.error = 0.5;
    const auto id = static_cast<std::uint64_t>(100 + p);
    for (auto& [image_id, im] : m.images) {
      const Eigen::Vector3d Xc = im.R * X + im.t;
      if (Xc.z() <= 0) continue;
      const Eigen::Vector2d n(Xc.x() / Xc.z(), Xc.y() / Xc.z());
      const Eigen::Vector2d ideal(K[0] * n.x() + K[2], K[4] * n.y() + K[5]);
      const Eigen::Vector2d pixel = distort_pixel(camera, ideal);
      if (pixel.x() < 0 || pixel.y() < 0 || pixel.x() > static_cast<double>(camera.width - 1) ||
          pixel.y() > static_cast<double>(camera.height - 1))
        continue;
      point.track.push_back({image_id, static_cast<std::uint32_t>(im.points2D.size())});
      im.points2D.push_back(pixel);
      im.point3D_ids.push_back(static_cast<std::int64_t>(id));
    }
    if (point.track.size() >= 2) {
      m.points[id] = point;
    } else {  // a point seen once is no 3-D point: leave its 2-D point without one
      for (const TrackElement& e : point.track)
        m.images[e.image_id].point3D_ids[e.point2D_index] = kNoPoint3D;
    }
  }
  return m;
}

inline Eigen::Quaterniond quaternion_of(const ColmapImage& im) {
  Eigen::Quaterniond q(im.R);
  if (q.w() < 0) q.coeffs() *= -1;
  return q;
}

// The three text files, in COLMAP's layout and pixel convention.
inline void write_text_model(const Reconstruction& m, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::ofstream cams(dir + "/cameras.txt"), ims(dir + "/images.txt"), pts(dir + "/points3D.txt");
  for (std::ofstream* f : {&cams, &ims, &pts}) f->precision(17);
  cams << "# Camera list with one line of data per camera:\n# Number of cameras: "
       << m.cameras.size() << "\n";
  for (const auto& [id, c] : m.cameras) {
    cams << id << " " << camera_model_name(c.model) << " " << c.width << " " << c.height;
    for (double p : c.params) cams << " " << p;
    cams << "\n";
  }
  ims << "# Image list with two lines of data per image:\n";
  for (const auto& [id, im] : m.images) {
    const Eigen::Quaterniond q = quaternion_of(im);
    ims << id << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << " " << im.t.x()
        << " " << im.t.y() << " " << im.t.z() << " " << im.camera_id << " " << im.name << "\n";
    for (std::size_t k = 0; k < im.points2D.size(); ++k)
      ims << (k ? " " : "") << project_to_colmap_pixel(im.points2D[k].x()) << " "
          << project_to_colmap_pixel(im.points2D[k].y()) << " " << im.point3D_ids[k];
    ims << "\n";
  }
  pts << "# 3D point list with one line of data per point:\n";
  for (const auto& [id, p] : m.points) {
    pts << id << " " << p.xyz.x() << " " << p.xyz.y() << " " << p.xyz.z() << " 10 20 30 "
        << p.error;
    for (const TrackElement& e : p.track) pts << " " << e.image_id << " " << e.point2D_index;
    pts << "\n";
  }
}

template <class T>
void put(std::ofstream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

// The three binary files, in COLMAP's layout and pixel convention.
inline void write_binary_model(const Reconstruction& m, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::ofstream cams(dir + "/cameras.bin", std::ios::binary);
  put<std::uint64_t>(cams, m.cameras.size());
  for (const auto& [id, c] : m.cameras) {
    put<std::uint32_t>(cams, id);
    put<std::int32_t>(cams, camera_model_id(c.model));
    put<std::uint64_t>(cams, static_cast<std::uint64_t>(c.width));
    put<std::uint64_t>(cams, static_cast<std::uint64_t>(c.height));
    for (double p : c.params) put<double>(cams, p);
  }
  std::ofstream ims(dir + "/images.bin", std::ios::binary);
  put<std::uint64_t>(ims, m.images.size());
  for (const auto& [id, im] : m.images) {
    put<std::uint32_t>(ims, id);
    const Eigen::Quaterniond q = quaternion_of(im);
    for (double v : {q.w(), q.x(), q.y(), q.z(), im.t.x(), im.t.y(), im.t.z()}) put<double>(ims, v);
    put<std::uint32_t>(ims, im.camera_id);
    ims.write(im.name.c_str(), static_cast<std::streamsize>(im.name.size() + 1));
    put<std::uint64_t>(ims, im.points2D.size());
    for (std::size_t k = 0; k < im.points2D.size(); ++k) {
      put<double>(ims, project_to_colmap_pixel(im.points2D[k].x()));
      put<double>(ims, project_to_colmap_pixel(im.points2D[k].y()));
      put<std::uint64_t>(ims, im.point3D_ids[k] == kNoPoint3D
                                  ? ~std::uint64_t{0}
                                  : static_cast<std::uint64_t>(im.point3D_ids[k]));
    }
  }
  std::ofstream pts(dir + "/points3D.bin", std::ios::binary);
  put<std::uint64_t>(pts, m.points.size());
  for (const auto& [id, p] : m.points) {
    put<std::uint64_t>(pts, id);
    for (int k = 0; k < 3; ++k) put<double>(pts, p.xyz[k]);
    for (std::uint8_t c : {10, 20, 30}) put<std::uint8_t>(pts, c);
    put<double>(pts, p.error);
    put<std::uint64_t>(pts, p.track.size());
    for (const TrackElement& e : p.track) {
      put<std::uint32_t>(pts, e.image_id);
      put<std::uint32_t>(pts, e.point2D_index);
    }
  }
}

}  // namespace oanet::test
