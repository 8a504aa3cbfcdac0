#include "amr/runtime/run_node.hpp"
#include "odom_fusion_node.hpp"

int main(int argc, char** argv) {
  return amr::runNode<amr::odom_fusion::OdomFusionNode>(
      argc, argv, "odom_fusion",
      "wheel odometry (/odom) + IMU (/imu) through an orientation filter and an EKF: "
      "/odometry/filtered with the filter's covariance, odom -> base_footprint on /tf, "
      "/diagnostics");
}
