#pragma once
/// The one place that converts between Bullet's types (float build: btScalar = float) and the
/// Eigen types the rest of rovernav uses. Included only by sim/*.cc, never by a public header.
#include <btBulletCollisionCommon.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rover::sim::bt {

inline btVector3 ToBt(const Eigen::Vector3d& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}
inline btVector3 ToBt(const Eigen::Vector3f& v) { return btVector3(v.x(), v.y(), v.z()); }

inline Eigen::Vector3d ToEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Vector3f ToEigenF(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

inline btQuaternion ToBt(const Eigen::Quaterniond& q) {
  return btQuaternion(static_cast<btScalar>(q.x()), static_cast<btScalar>(q.y()),
                      static_cast<btScalar>(q.z()), static_cast<btScalar>(q.w()));
}
inline Eigen::Quaterniond ToEigen(const btQuaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }

inline btTransform ToBt(const Eigen::Isometry3d& X) {
  return btTransform(ToBt(Eigen::Quaterniond(X.rotation()).normalized()),
                     ToBt(Eigen::Vector3d(X.translation())));
}
inline Eigen::Isometry3d ToEigen(const btTransform& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = ToEigen(t.getRotation()).normalized().toRotationMatrix();
  X.translation() = ToEigen(t.getOrigin());
  return X;
}

}  // namespace rover::sim::bt
