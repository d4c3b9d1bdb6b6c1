#include "transform/BaseMotion.h"
#include "container/FormatConstants.h"

#include <Eigen/Dense>

#include <cmath>

namespace awc {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct GroupFrame {
  Vector3d centroid = Vector3d::Zero();
  double radius = 1;  // RMS distance to the centroid (1 if degenerate)
  int count = 0;
};

// Reference centroid and radius per group.
std::vector<GroupFrame> groupFrames(const BaseMotion& m, const double* ref) {
  std::vector<GroupFrame> g(m.numGroups());
  const size_t nb = m.group.size();
  for (size_t k = 0; k < nb; ++k) {
    GroupFrame& f = g[size_t(m.group[k])];
    f.centroid += Vector3d(ref[3 * k], ref[3 * k + 1], ref[3 * k + 2]);
    ++f.count;
  }
  for (auto& f : g) f.centroid /= double(std::max(f.count, 1));
  std::vector<double> r2(g.size(), 0.0);
  for (size_t k = 0; k < nb; ++k) {
    const GroupFrame& f = g[size_t(m.group[k])];
    r2[size_t(m.group[k])] += (Vector3d(ref[3 * k], ref[3 * k + 1], ref[3 * k + 2]) - f.centroid).squaredNorm();
  }
  for (size_t i = 0; i < g.size(); ++i) {
    const double r = std::sqrt(r2[i] / double(std::max(g[i].count, 1)));
    g[i].radius = r > 0 ? r : 1.0;
  }
  return g;
}

Matrix3d rotationFromVector(const Vector3d& w) {
  const double angle = w.norm();
  if (!(angle > 0)) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

} // namespace

void BaseMotion::analyze(const double* base, const double* ref, const double* baseScale, double* motion,
                         double* residual) const {
  const size_t nb = group.size(), ng = numGroups();
  const std::vector<GroupFrame> frames = groupFrames(*this, ref);
  Vector3d G = Vector3d::Zero();
  std::vector<Vector3d> mean(ng, Vector3d::Zero());
  for (size_t k = 0; k < nb; ++k) {
    const Vector3d x(base[3 * k], base[3 * k + 1], base[3 * k + 2]);
    const Vector3d r(ref[3 * k], ref[3 * k + 1], ref[3 * k + 2]);
    G += (x - r) / double(nb);
    mean[size_t(group[k])] += x / double(frames[size_t(group[k])].count);
  }
  // Kabsch per group: the rotation taking the centred reference points to
  // the centred current points.
  std::vector<Matrix3d> H(ng, Matrix3d::Zero());
  for (size_t k = 0; k < nb; ++k) {
    const size_t g = size_t(group[k]);
    const Vector3d x = Vector3d(base[3 * k], base[3 * k + 1], base[3 * k + 2]) - mean[g];
    const Vector3d r = Vector3d(ref[3 * k], ref[3 * k + 1], ref[3 * k + 2]) - frames[g].centroid;
    H[g] += r * x.transpose();
  }
  std::vector<Matrix3d> Q(ng, Matrix3d::Identity());
  for (int a = 0; a < 3; ++a) motion[a] = G[a] * globalScale;
  for (size_t g = 0; g < ng; ++g) {
    if (frames[g].count >= 3) {
      Eigen::JacobiSVD<Matrix3d> svd(H[g], Eigen::ComputeFullU | Eigen::ComputeFullV);
      Matrix3d V = svd.matrixV();
      const Matrix3d U = svd.matrixU();
      // A rank-deficient fit (collinear points) gives no reliable rotation.
      if (svd.singularValues()[1] > format::kBaseMotionRank * svd.singularValues()[0]) {
        if ((V * U.transpose()).determinant() < 0) V.col(2) *= -1;
        Q[g] = V * U.transpose();
      }
    }
    const Eigen::AngleAxisd aa(Q[g]);
    const Vector3d w = aa.angle() * aa.axis();
    const Vector3d t = mean[g] - frames[g].centroid - G;
    for (int a = 0; a < 3; ++a) {
      motion[3 + 6 * g + size_t(a)] = t[a] * groupScale[g];
      motion[6 + 6 * g + size_t(a)] = w[a] * groupScale[g] * frames[g].radius;
    }
  }
  for (size_t k = 0; k < nb; ++k) {
    const size_t g = size_t(group[k]);
    const Vector3d r(ref[3 * k], ref[3 * k + 1], ref[3 * k + 2]);
    const Vector3d predicted = Q[g] * (r - frames[g].centroid) + mean[g];
    for (int a = 0; a < 3; ++a) residual[3 * k + size_t(a)] = (base[3 * k + size_t(a)] - predicted[a]) * baseScale[k];
  }
}

void BaseMotion::synthesize(const double* motion, const double* residual, const double* ref,
                            const double* baseScale, double* base) const {
  const size_t nb = group.size(), ng = numGroups();
  const std::vector<GroupFrame> frames = groupFrames(*this, ref);
  const Vector3d G = Vector3d(motion[0], motion[1], motion[2]) / globalScale;
  std::vector<Matrix3d> Q(ng);
  std::vector<Vector3d> centre(ng);
  for (size_t g = 0; g < ng; ++g) {
    const Vector3d t = Vector3d(motion[3 + 6 * g], motion[4 + 6 * g], motion[5 + 6 * g]) / groupScale[g];
    const Vector3d w = Vector3d(motion[6 + 6 * g], motion[7 + 6 * g], motion[8 + 6 * g]) /
                       (groupScale[g] * frames[g].radius);
    Q[g] = rotationFromVector(w);
    centre[g] = frames[g].centroid + G + t;
  }
  for (size_t k = 0; k < nb; ++k) {
    const size_t g = size_t(group[k]);
    const Vector3d r(ref[3 * k], ref[3 * k + 1], ref[3 * k + 2]);
    const Vector3d x = Q[g] * (r - frames[g].centroid) + centre[g];
    for (int a = 0; a < 3; ++a) base[3 * k + size_t(a)] = x[a] + residual[3 * k + size_t(a)] / baseScale[k];
  }
}

} // namespace awc
