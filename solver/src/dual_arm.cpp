#include "vpsc/dual_arm.hpp"

namespace vpsc {

DualArmKinematics::DualArmKinematics(const RobotPair& pair)
    : pair_(pair),
      kin_{KinematicsData(pair.manipulator.model), KinematicsData(pair.camera_arm.model)},
      q_{Eigen::VectorXd::Zero(pair.manipulatorDof()), Eigen::VectorXd::Zero(pair.cameraDof())} {
  const LinkFrame& tip = pair.manipulator.model.tip();
  tip_body_ = tip.body;
  X_tipbody_tip_ = tip.X_body_link;
  const LinkFrame& cam = pair.camera_arm.model.link(pair.camera_link);
  camera_body_ = cam.body;
  X_cambody_camlink_ = cam.X_body_link;
  for (int arm = 0; arm < 2; ++arm) {
    const auto& caps = model(arm).capsules();
    for (size_t i = 0; i < caps.size(); ++i) {
      WorldCapsule w;
      w.arm = arm;
      w.body = caps[i].body;
      w.model_index = static_cast<int>(i);
      w.radius = caps[i].capsule.radius;
      capsules.push_back(w);
    }
  }
  update(pair.startConfiguration());
}

void DualArmKinematics::update(const Eigen::VectorXd& theta) {
  q_[0] = theta.head(pair_.manipulatorDof());
  q_[1] = theta.tail(pair_.cameraDof());
  forwardKinematics(pair_.manipulator.model, pair_.manipulator.X_W_base, q_[0], kin_[0]);
  forwardKinematics(pair_.camera_arm.model, pair_.camera_arm.X_W_base, q_[1], kin_[1]);

  const Eigen::Isometry3d X_W_tip = kin_[0].X_W_body[tip_body_] * X_tipbody_tip_;
  p_W_tip = X_W_tip.translation();
  R_W_tip = X_W_tip.linear();
  manipulation_axis_W = R_W_tip * pair_.manipulation_axis_tip;
  p_W_visual_target = X_W_tip * pair_.visual_target_tip;

  const Eigen::Isometry3d X_W_camlink = kin_[1].X_W_body[camera_body_] * X_cambody_camlink_;
  p_W_camera = X_W_camlink * pair_.camera_position_link;
  camera_forward_W = X_W_camlink.linear() * pair_.camera_optical_axis_link;
  camera_up_W = X_W_camlink.linear() * pair_.camera_up_axis_link;
  camera_side_W = camera_forward_W.cross(camera_up_W);
  R_W_camera.col(0) = camera_side_W;
  R_W_camera.col(1) = -camera_up_W;
  R_W_camera.col(2) = camera_forward_W;

  for (WorldCapsule& w : capsules) {
    const Capsule& c = model(w.arm).capsules()[w.model_index].capsule;
    const Eigen::Isometry3d& X = kin_[w.arm].X_W_body[w.body];
    w.a_W = X * c.a;
    w.b_W = X * c.b;
  }
}

}  // namespace vpsc
