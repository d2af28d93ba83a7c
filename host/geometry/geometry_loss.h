// The host-side losses on e_hat (shared by the CPU reference and the Vulkan path's host step):
//   geometry loss  L_geo = mean_b mean_j min(episym(virt_bj, e_b), margin)   (400 virtual pts)
//   L2 loss        L_2   = mean_b min(|e_b − e_gt,b|², |e_b + e_gt,b|²)        (logged only)
// and E_gt = [t]× R, unit Frobenius norm, row-major.
#pragma once
#include <cstdint>
#include <type_traits>

namespace oanet {

// Ground-truth essential matrix of one pair: |R| 3×3 row-major, |t| 3 → |e| 9, unit norm.
template <class T>
void essential_from_pose(const T* R, const T* t, T* e);

// |virt|: B×V×4, |e_hat|: B×9. Returns L_geo (unweighted). If |d_e_hat| is non-null, writes
// dL_geo/de_hat (B×9, overwrite); its type does not take part in deduction, so nullptr works.
// The gradient flows where episym < margin and is zero where it is clamped.
template <class T>
T geometry_loss(const T* virt, const T* e_hat, std::int64_t batch, std::int64_t n_virtual,
                double margin, std::type_identity_t<T>* d_e_hat);

// |e_gt|, |e_hat|: B×9. Returns L_2.
template <class T>
T essential_l2_loss(const T* e_hat, const T* e_gt, std::int64_t batch);

}  // namespace oanet
