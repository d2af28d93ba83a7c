#include "host/colmap/pose_comparison.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "base/error.h"
#include "host/colmap/pair_selection.h"
#include "host/core/json_text.h"

namespace oanet {
namespace {

struct Pose {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

Pose pose_of(const PairEntry& e) {
  Pose p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.R(r, c) = e.R[static_cast<std::size_t>(r * 3 + c)];
    p.t[r] = e.t[static_cast<std::size_t>(r)];
  }
  return p;
}

ErrorSummary summarize(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return {n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2, v.back()};
}

// atan2 of |a × b| and a · b: exact for nearly parallel vectors, where acos is not.
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
}

// World-to-camera GT poses of every image the GT pairs connect to the first pair's image 0,
// chained through T_0to1 (X1 = R X0 + t), in the frame of that image.
std::map<std::string, Pose> chain_ground_truth(const std::vector<PairEntry>& gt) {
  std::map<std::string, Pose> poses;
  poses[gt.front().image0] = {Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
  for (bool grew = true; grew;) {
    grew = false;
    for (const PairEntry& e : gt) {
      const Pose T = pose_of(e);
      const bool has0 = poses.count(e.image0) == 1, has1 = poses.count(e.image1) == 1;
      if (has0 && !has1) {
        const Pose& a = poses[e.image0];
        poses[e.image1] = {T.R * a.R, T.R * a.t + T.t};
        grew = true;
      } else if (has1 && !has0) {
        const Pose& b = poses[e.image1];
        poses[e.image0] = {T.R.transpose() * b.R, T.R.transpose() * (b.t - T.t)};
        grew = true;
      }
    }
  }
  return poses;
}

// The rotation Q of the gauge (X_gt = s·Q·X_model + d, so a camera's world-to-camera rotation
// in the GT frame is R·Qᵀ) that best aligns the orientations: Q maximizes Σ tr(Q·R_iᵀ·G_i)
// (least squares in the Frobenius norm), the SO(3) projection of Σ R_iᵀ G_i transposed. Not the
// centres' similarity: that leaves the rotation about the path free where the centres are
// nearly collinear (a sweep along a facade).
Eigen::Matrix3d orientation_alignment(const std::vector<Eigen::Matrix3d>& model,
                                      const std::vector<Eigen::Matrix3d>& truth) {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < model.size(); ++i) N += model[i].transpose() * truth[i];
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(N, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixV() * D * svd.matrixU().transpose();
}

void align_cameras(const std::map<std::string, const ColmapImage*>& by_name,
                   const std::vector<PairEntry>& gt, PoseComparison& c) {
  std::vector<Eigen::Vector3d> model, truth;
  std::vector<Eigen::Matrix3d> model_R, truth_R;
  for (const auto& [name, pose] : chain_ground_truth(gt)) {
    const auto it = by_name.find(name);
    if (it == by_name.end()) continue;
    model.push_back(-it->second->R.transpose() * it->second->t);
    truth.push_back(-pose.R.transpose() * pose.t);
    model_R.push_back(it->second->R);
    truth_R.push_back(pose.R);
  }
  if (model.size() < 3) return;
  Eigen::Matrix3Xd src(3, model.size()), dst(3, truth.size());
  for (std::size_t i = 0; i < model.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = model[i];
    dst.col(static_cast<Eigen::Index>(i)) = truth[i];
  }
  const Eigen::Matrix4d S = Eigen::umeyama(src, dst, true);
  std::vector<double> errors, orientation;
  for (std::size_t i = 0; i < model.size(); ++i)
    errors.push_back(
        (S.topLeftCorner<3, 3>() * model[i] + S.topRightCorner<3, 1>() - truth[i]).norm());
  const Eigen::Matrix3d Q = orientation_alignment(model_R, truth_R);
  for (std::size_t i = 0; i < model.size(); ++i)
    orientation.push_back(rotation_angle_deg(model_R[i] * Q.transpose() * truth_R[i].transpose()));
  c.aligned_cameras = static_cast<std::int64_t>(model.size());
  c.centre_error = summarize(errors);
  c.orientation_deg = summarize(orientation);
  c.scale = std::cbrt(S.topLeftCorner<3, 3>().determinant());
}

}  // namespace

PoseComparison compare_with_ground_truth(const Reconstruction& model,
                                         const std::vector<PairEntry>& gt,
                                         const std::string& gt_path) {
  std::map<std::string, const ColmapImage*> by_name;
  for (const auto& [id, image] : model.images) by_name[image.name] = &image;
  PoseComparison c;
  c.gt_pairs = static_cast<std::int64_t>(gt.size());
  std::set<std::string> missing;
  std::vector<double> rotation, translation;
  for (const PairEntry& e : gt) {
    const auto a = by_name.find(e.image0), b = by_name.find(e.image1);
    if (a == by_name.end()) missing.insert(e.image0);
    if (b == by_name.end()) missing.insert(e.image1);
    if (a == by_name.end() || b == by_name.end()) continue;
    const RelativePose m = relative_pose(*a->second, *b->second);
    const Pose g = pose_of(e);
    PairPoseError p{e.image0, e.image1, rotation_angle_deg(m.R * g.R.transpose()),
                    angle_deg(m.t, g.t)};
    OANET_CHECK(std::isfinite(p.translation_deg), gt_path, ", line ", e.line, ": ", e.image0, " ",
                e.image1, " has a zero translation (in the model or the GT): no direction");
    rotation.push_back(p.rotation_deg);
    translation.push_back(p.translation_deg);
    c.pairs.push_back(p);
  }
  c.unregistered.assign(missing.begin(), missing.end());
  OANET_CHECK(!c.pairs.empty(), gt_path, ": none of its ", gt.size(),
              " pairs has both images registered in ", model.source,
              " (are the image names the same, relative to the same folder?)");
  c.rotation_deg = summarize(rotation);
  c.translation_deg = summarize(translation);
  align_cameras(by_name, gt, c);
  return c;
}

std::string pose_comparison_json(const PoseComparison& c, const std::string& model,
                                 const std::string& gt_path) {
  std::ostringstream o;
  auto summary = [&](const char* name, const ErrorSummary& s) {
    o << "\"" << name << "\": {\"median\": " << json_number(s.median)
      << ", \"worst\": " << json_number(s.worst) << "}";
  };
  o << "{\"model\": " << json_string(model) << ", \"ground_truth\": " << json_string(gt_path)
    << ", \"gt_pairs\": " << c.gt_pairs << ", \"compared_pairs\": " << c.pairs.size()
    << ", \"unregistered\": [";
  for (std::size_t i = 0; i < c.unregistered.size(); ++i)
    o << (i ? ", " : "") << json_string(c.unregistered[i]);
  o << "], ";
  summary("rotation_deg", c.rotation_deg);
  o << ", ";
  summary("translation_deg", c.translation_deg);
  o << ", \"aligned_cameras\": " << c.aligned_cameras << ", ";
  summary("centre_error", c.centre_error);
  o << ", ";
  summary("orientation_deg", c.orientation_deg);
  o << ", \"scale\": " << json_number(c.scale) << ", \"pairs\": [";
  for (std::size_t i = 0; i < c.pairs.size(); ++i) {
    const PairPoseError& p = c.pairs[i];
    o << (i ? ", " : "") << "{\"image0\": " << json_string(p.image0)
      << ", \"image1\": " << json_string(p.image1)
      << ", \"rotation_deg\": " << json_number(p.rotation_deg)
      << ", \"translation_deg\": " << json_number(p.translation_deg) << "}";
  }
  o << "]}\n";
  return o.str();
}

}  // namespace oanet
