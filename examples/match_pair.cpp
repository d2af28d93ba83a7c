// match_pair CKPT.h5 IMG0 IMG1 [fx fy cx cy [DEVICE]]: OANet matches of two images through the installed
// library (find_package(oanet_vk) → oanet_vk::oanet). With the intrinsics (the same camera for
// both images) it also prints the relative pose; DEVICE is auto (default), vulkan or cpu.
#include <oanet/matcher.h>

#include <cstdio>
#include <cstdlib>
#include <optional>

int main(int argc, char** argv) {
  if (argc != 4 && argc != 8 && argc != 9) {
    std::fprintf(stderr, "usage: match_pair CKPT.h5 IMG0 IMG1 [fx fy cx cy [DEVICE]]\n");
    return 2;
  }
  std::optional<oanet::CameraIntrinsics> K;
  if (argc >= 8)
    K = oanet::CameraIntrinsics{std::atof(argv[4]), std::atof(argv[5]), std::atof(argv[6]),
                                std::atof(argv[7])};
  try {
    oanet::MatcherOptions options;
    options.checkpoint = argv[1];
    options.features = 500;
    if (argc == 9) options.device = argv[8];
    oanet::Matcher matcher(options);
    const oanet::MatchOutput out = matcher.match_images(argv[2], argv[3], K, K);
    std::printf("%zu keypoints, %zu keypoints, %zu matches, %zu inliers on %s\n",
                out.keypoints0.size(), out.keypoints1.size(), out.matches.size(), out.inliers,
                matcher.device().c_str());
    if (out.pose_ok)
      std::printf("t = (%.3f, %.3f, %.3f)\n", out.t[0], out.t[1], out.t[2]);
  } catch (const oanet::MatcherError& e) {
    std::fprintf(stderr, "match_pair: %s\n", e.what());
    return 1;
  }
  return 0;
}
