// gtests of the EKF-SLAM library (thesis appendix A): models and Jacobians, prediction and
// update against the dense textbook formulas, convergence, consistency (NEES), deletion,
// data association, localization-only mode, health reporting and map files.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "coop_mapping/slam/ekf_slam.h"
#include "coop_mapping/slam/loop_simulation.h"
#include "coop_mapping/slam/map_io.h"
#include "coop_mapping/slam/models.h"

using namespace coop_mapping::slam;

namespace {

// Wilson-Hilferty approximation of the chi-square quantile (accurate to < 0.5 % for k >= 10).
double chi2Quantile(double z, double k) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}
constexpr double kZ975 = 1.959964;

double minEigen(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

template <typename F>
Eigen::Matrix3d numericJacobian(F f, const Eigen::Vector3d& x, bool wrap_row1 = false) {
  Eigen::Matrix3d J;
  const double h = 1e-6;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d a = x, b = x;
    a(i) += h;
    b(i) -= h;
    Eigen::Vector3d d = f(a) - f(b);
    if (wrap_row1) d(1) = wrapAngle(d(1));
    J.col(i) = d / (2 * h);
  }
  return J;
}

Observation obsOf(const Eigen::Vector3d& pose, const Eigen::Vector3d& f, uint8_t cls,
                  const Eigen::Vector3d& so = Eigen::Vector3d::Zero(), uint32_t id = 0) {
  Observation o;
  o.z = observe(pose, f, so);
  o.landmark_class = cls;
  o.landmark_id = id;
  o.sensor_offset = so;
  return o;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Models and Jacobians
// ---------------------------------------------------------------------------------------
TEST(SlamModels, ObservationJacobiansMatchNumerical) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d pose(5 * u(rng), 5 * u(rng), M_PI * u(rng));
    const Eigen::Vector3d so(0.3 * u(rng), 0.2 * u(rng), 1.0 + 0.3 * u(rng));
    Eigen::Vector3d f(pose(0) + 2 + 4 * std::abs(u(rng)), pose(1) + 3 * u(rng), 2 * u(rng) + 1);
    Eigen::Matrix3d Hv, Hf;
    observe(pose, f, so, &Hv, &Hf);
    const Eigen::Matrix3d Nv =
        numericJacobian([&](const Eigen::Vector3d& p) { return observe(p, f, so); }, pose, true);
    const Eigen::Matrix3d Nf =
        numericJacobian([&](const Eigen::Vector3d& l) { return observe(pose, l, so); }, f, true);
    EXPECT_LE((Hv - Nv).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
    EXPECT_LE((Hf - Nf).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
  }
}

TEST(SlamModels, InverseObservationJacobiansAndRoundTrip) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d pose(5 * u(rng), 5 * u(rng), M_PI * u(rng));
    const Eigen::Vector3d so(0.3 * u(rng), 0.2 * u(rng), 1.1);
    const Eigen::Vector3d z(1 + 5 * std::abs(u(rng)), 0.8 * u(rng), 0.5 * u(rng));
    Eigen::Matrix3d Gv, Gz;
    const Eigen::Vector3d f = inverseObserve(pose, z, so, &Gv, &Gz);
    // Round trip h(g(z)) = z.
    const Eigen::Vector3d z2 = observe(pose, f, so);
    EXPECT_NEAR(z2(0), z(0), 1e-9);
    EXPECT_NEAR(wrapAngle(z2(1) - z(1)), 0, 1e-9);
    EXPECT_NEAR(z2(2), z(2), 1e-9);
    const Eigen::Matrix3d Nv =
        numericJacobian([&](const Eigen::Vector3d& p) { return inverseObserve(p, z, so); }, pose);
    const Eigen::Matrix3d Nz =
        numericJacobian([&](const Eigen::Vector3d& zz) { return inverseObserve(pose, zz, so); }, z);
    EXPECT_LE((Gv - Nv).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LE((Gz - Nz).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(SlamModels, ElevationUsesSensorHeight) {
  // A landmark at the camera's height straight ahead has zero elevation and its range is the
  // horizontal distance from the camera (not from the robot's ground point as in eq. A.11).
  const Eigen::Vector3d so(0.2, 0.0, 1.1);
  const Eigen::Vector3d z = observe(Eigen::Vector3d(1, 2, 0), Eigen::Vector3d(4.2, 2, 1.1), so);
  EXPECT_NEAR(z(0), 3.0, 1e-12);
  EXPECT_NEAR(z(1), 0.0, 1e-12);
  EXPECT_NEAR(z(2), 0.0, 1e-12);
  // 45 degrees up.
  const Eigen::Vector3d z2 =
      observe(Eigen::Vector3d(0, 0, M_PI / 2), Eigen::Vector3d(0, 1.2, 2.1), so);
  EXPECT_NEAR(z2(2), M_PI / 4, 1e-12);
  EXPECT_NEAR(z2(0), std::sqrt(2.0), 1e-12);
}

TEST(SlamModels, MotionJacobianAndOdometryIncrement) {
  const Eigen::Vector3d pose(1, 2, 0.7);
  Eigen::Matrix3d F;
  motionModel(pose, 0.3, 0.1, &F);
  const Eigen::Matrix3d N = numericJacobian(
      [&](const Eigen::Vector3d& p) { return motionModel(p, 0.3, 0.1); }, pose, false);
  EXPECT_LE((F - N).cwiseAbs().maxCoeff(), 1e-6);
  const Eigen::Vector3d p2 = motionModel(pose, -0.25, 0.2);
  const Eigen::Vector2d inc = odometryIncrement(pose, p2);
  EXPECT_NEAR(inc(0), -0.25, 1e-12);
  EXPECT_NEAR(inc(1), 0.2, 1e-12);
}

TEST(SlamModels, ProcessNoiseIsCovarianceOfWheelNoise) {
  // Q of A.6-A.8 equals the sample covariance of the pose after one step with independent
  // wheel-speed noise sigma_v (Monte Carlo, 3 standard errors).
  const double sigma = 0.05, D = 0.5, dt = 0.1, v = 0.4, w = 0.3;
  const Eigen::Vector3d pose(0, 0, 0.4);
  const Eigen::Matrix3d Q = processNoise(pose, v * dt, w * dt, dt, sigma, D);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, sigma);
  const int N = 20000;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d mean = motionModel(pose, v * dt, w * dt);
  for (int i = 0; i < N; ++i) {
    const double ur = v + 0.5 * w * D + n(rng), ul = v - 0.5 * w * D + n(rng);
    Eigen::Vector3d d = motionModel(pose, 0.5 * (ur + ul) * dt, (ur - ul) / D * dt) - mean;
    C += d * d.transpose();
  }
  C /= N;
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(C(i, i), Q(i, i), 3 * Q(i, i) * std::sqrt(2.0 / N) + 1e-15) << i;
}

// ---------------------------------------------------------------------------------------
// Prediction and update equal the dense formulas (A.14, A.20-A.23)
// ---------------------------------------------------------------------------------------
class SlamSmallMap : public ::testing::Test {
 protected:
  void SetUp() override {
    EkfConfig cfg;
    cfg.max_misses = 0;
    ekf = EkfSlam(cfg);
    ekf.reset(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal());
    so = Eigen::Vector3d(0.2, 0.06, 1.1);
    lms = {{3, 1, 1.5}, {4, -1, 0.5}, {2.5, 0.3, 2.0}, {5, 2, 1.0}};
    for (const auto& f : lms) {
      ekf.addLandmark(obsOf(ekf.pose(), f, kClassDoor, so));
      ekf.predict(0.1, 0.05, 0.1);
    }
  }
  EkfSlam ekf;
  Eigen::Vector3d so;
  std::vector<Eigen::Vector3d> lms;
};

TEST_F(SlamSmallMap, PredictEqualsDenseFormula) {
  const Eigen::MatrixXd P = ekf.covariance();
  const Eigen::Vector3d pose = ekf.pose();
  const double ds = 0.2, dth = -0.1, dt = 0.2;
  Eigen::Matrix3d F;
  motionModel(pose, ds, dth, &F);
  Eigen::MatrixXd Fx = Eigen::MatrixXd::Identity(P.rows(), P.cols());
  Fx.topLeftCorner<3, 3>() = F;
  Eigen::MatrixXd expect = Fx * P * Fx.transpose();
  expect.topLeftCorner<3, 3>() +=
      processNoise(pose, ds, dth, dt, ekf.config().sigma_v, ekf.config().wheel_distance);
  ekf.predict(ds, dth, dt);
  EXPECT_LE((ekf.covariance() - expect).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_F(SlamSmallMap, UpdateEqualsDenseFormula) {
  const Eigen::MatrixXd P = ekf.covariance();
  const Eigen::VectorXd x = ekf.state();
  Observation o = obsOf(ekf.pose(), lms[2] + Eigen::Vector3d(0.02, -0.01, 0.01), kClassDoor, so);
  Eigen::Matrix3d Hv, Hf;
  const Eigen::Vector3d zhat = observe(x.head<3>(), x.segment<3>(3 + 3 * 2), so, &Hv, &Hf);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, P.rows());
  H.leftCols<3>() = Hv;
  H.block<3, 3>(0, 3 + 3 * 2) = Hf;
  Eigen::Matrix3d R = Eigen::Vector3d(0.03 * 0.03, 0.005 * 0.005, 0.005 * 0.005).asDiagonal();
  const Eigen::Matrix3d S = H * P * H.transpose() + R;
  const Eigen::MatrixXd W = P * H.transpose() * S.inverse();
  Eigen::Vector3d nu = o.z - zhat;
  nu(1) = wrapAngle(nu(1));
  const Eigen::VectorXd x_expect = x + W * nu;
  const Eigen::MatrixXd P_expect = P - W * S * W.transpose();
  ASSERT_TRUE(ekf.update(2, o));
  EXPECT_LE((ekf.state() - x_expect).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LE((ekf.covariance() - P_expect).cwiseAbs().maxCoeff(), 1e-10);
}

TEST_F(SlamSmallMap, DeleteKeepsCovarianceSymmetricPsdAndBlocks) {
  const Eigen::MatrixXd P = ekf.covariance();
  const Eigen::VectorXd x = ekf.state();
  const uint32_t id_kept = ekf.landmark(2).id;
  ekf.deleteLandmark(1);  // A.28-A.29
  ASSERT_EQ(ekf.numLandmarks(), 3u);
  const Eigen::MatrixXd Pn = ekf.covariance();
  ASSERT_EQ(Pn.rows(), 12);
  EXPECT_EQ((Pn - Pn.transpose()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GE(minEigen(Pn), -1e-12);
  // Blocks of the remaining entries are unchanged: rows/cols [0..5] and [9..14] of P.
  std::vector<Eigen::Index> keep = {0, 1, 2, 3, 4, 5, 9, 10, 11, 12, 13, 14};
  EXPECT_EQ((Pn - Eigen::MatrixXd(P(keep, keep))).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((ekf.state() - Eigen::VectorXd(x(keep))).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(ekf.indexOfId(id_kept), 1);
  // The filter still works after the deletion.
  ASSERT_TRUE(ekf.update(1, obsOf(ekf.pose(), lms[2], kClassDoor, so)));
  EXPECT_GE(minEigen(ekf.covariance()), -1e-12);
  EXPECT_TRUE(ekf.checkCovariance(false));
}

// ---------------------------------------------------------------------------------------
// Convergence of a static robot re-observing one landmark
// ---------------------------------------------------------------------------------------
TEST(SlamModels, MotionDurationIsTheTimeTheWheelsTurned) {
  // Encoders did not tick: no wheel noise, whatever the stamps' difference.
  EXPECT_EQ(motionDuration(0.0, 0.0, 0.5, 0.0, 0.0), 0.0);
  EXPECT_EQ(motionDuration(0.0, 0.0, 0.5, 0.3, 0.1), 0.0);
  // Speeds unknown (0): the stamps' difference.
  EXPECT_DOUBLE_EQ(motionDuration(0.01, 0.0, 0.02), 0.02);
  // A step of 0.2 s at 0.3 m/s stamped 0.55 s after the previous one: 0.2 s.
  EXPECT_NEAR(motionDuration(0.06, 0.0, 0.55, 0.3, 0.0), 0.2, 1e-12);
  // Turning in place at -1 rad/s by 0.15 rad: 0.15 s (ds = 0 does not shorten it).
  EXPECT_NEAR(motionDuration(0.0, -0.15, 0.55, 0.0, -1.0), 0.15, 1e-12);
  // Never longer than the stamps' difference (merged steps, speeds of the last one only).
  EXPECT_DOUBLE_EQ(motionDuration(0.3, 0.0, 0.1, 0.3, 0.0), 0.1);
  EXPECT_EQ(motionDuration(0.1, 0.1, 0.0, 0.3, 0.3), 0.0);
  EXPECT_EQ(motionDuration(0.1, 0.1, -1.0), 0.0);
}

TEST(SlamFilter, BearingNoiseFloorWidensOnlyNarrowerBearings) {
  // With P = 0 a new landmark's covariance is Gz R Gz^T (A.27): across the ray its standard
  // deviation is r * sigma_bearing, so the floor shows there directly.
  const Eigen::Vector3d so(0.2, 0.06, 1.1), pose(0, 0, 0), f(10.2, 0.06, 1.1);  // 10 m ahead
  auto lateralSd = [&](double floor, double sigma_b) {
    EkfConfig cfg;
    cfg.min_sigma_bearing = floor;
    EkfSlam ekf(cfg);
    ekf.reset(pose);
    Observation o = obsOf(pose, f, kClassDoor, so);
    o.R = Eigen::Vector3d(0.03 * 0.03, sigma_b * sigma_b, 0.005 * 0.005).asDiagonal();
    EXPECT_EQ(ekf.processObservations({o}).added, 1);
    return std::sqrt(ekf.landmark(0).covariance(1, 1));
  };
  EXPECT_NEAR(lateralSd(0.0, 0.005), 10.0 * 0.005, 1e-3);
  EXPECT_NEAR(lateralSd(0.02, 0.005), 10.0 * 0.02, 1e-3);  // raised to the floor
  EXPECT_NEAR(lateralSd(0.02, 0.04), 10.0 * 0.04, 1e-3);   // wider than the floor: kept
}

TEST(SlamFilter, StaticRobotReobservingLandmarkConverges) {
  EkfConfig cfg;
  cfg.max_misses = 0;
  EkfSlam ekf(cfg);
  ekf.reset(Eigen::Vector3d(1, 1, 0.3));  // A.12: P = 0
  const Eigen::Vector3d so(0.2, 0.06, 1.1), f(4, 2, 1.6);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  auto noisy = [&]() {
    Observation o = obsOf(ekf.pose(), f, kClassExtinguisher, so);
    o.z += Eigen::Vector3d(cfg.sigma_range * n(rng), cfg.sigma_bearing * n(rng),
                           cfg.sigma_elevation * n(rng));
    return o;
  };
  auto r0 = ekf.processObservations({noisy()});
  ASSERT_EQ(r0.added, 1);
  const double tr0 = ekf.landmark(0).covariance.trace();
  const int N = 400;
  double prev = tr0;
  int matched = 1;
  for (int i = 1; i < N; ++i) {
    auto r = ekf.processObservations({noisy()});
    matched += r.matched;
    const double tr = ekf.landmark(0).covariance.trace();
    EXPECT_LE(tr, prev * (1 + 1e-9));  // information only grows
    prev = tr;
  }
  // A 99 % gate drops ~1 % of the valid observations; none may create a second landmark
  // unless beyond the 99.99 % new-landmark threshold.
  EXPECT_GE(matched, static_cast<int>(0.97 * N));
  EXPECT_LE(ekf.numLandmarks(), 2u);
  // With P_vv = 0 the landmark covariance is the measurement covariance / (number fused).
  EXPECT_NEAR(ekf.landmark(0).covariance.trace(), tr0 / matched, 0.02 * tr0 / matched);
  // Error within 3 sigma (per axis) of its own covariance; pose untouched (known exactly).
  const MapLandmark l = ekf.landmark(0);
  const Eigen::Vector3d e = l.position - f;
  EXPECT_LE(e.dot(l.covariance.ldlt().solve(e)), 14.16);  // chi2(3) 99.7 %
  EXPECT_LE((ekf.pose() - Eigen::Vector3d(1, 1, 0.3)).norm(), 1e-12);
  EXPECT_LE(e.norm(), 0.01);
}

// ---------------------------------------------------------------------------------------
// Consistency: 50 Monte-Carlo runs on the simulated loop, average NEES within 95 % bounds
// ---------------------------------------------------------------------------------------
TEST(SlamConsistency, MonteCarloAverageNeesWithinChiSquareBounds) {
  const int runs = 50;
  std::vector<double> nees_sum;
  std::vector<double> t;
  for (int run = 0; run < runs; ++run) {
    LoopSimConfig sc;
    sc.seed = 100 + run;
    sc.with_ids = true;  // consistency of the estimator, not of the data association
    sc.length = 30;      // a 30 x 12 m loop keeps 50 runs fast
    sc.width = 12;
    LoopSimulation sim(sc);
    const auto steps = sim.run();
    EkfConfig cfg;
    cfg.sigma_v = sc.sigma_v;
    cfg.max_misses = 0;
    EkfSlam ekf(cfg);
    ekf.reset(sim.startPose());
    size_t f = 0;
    for (size_t k = 1; k < steps.size(); ++k) {
      const auto& s = steps[k];
      ekf.predict(s.ds, s.dtheta, s.dt);
      if (!s.has_frame) continue;
      ekf.processObservations(s.observations);
      const double nees = poseNees(s.true_pose, ekf.pose(), ekf.poseCovariance());
      if (nees_sum.size() <= f) {
        nees_sum.push_back(0);
        t.push_back(s.t);
      }
      nees_sum[f++] += nees;
    }
    ASSERT_EQ(ekf.health().innovation_not_pd, 0u);
  }
  const double lo = chi2Quantile(-kZ975, 3.0 * runs) / runs;
  const double hi = chi2Quantile(kZ975, 3.0 * runs) / runs;
  size_t inside = 0;
  double mean = 0;
  // Skip the first frames, where P_vv ~ 0 makes NEES numerically meaningless.
  const size_t first = 5;
  for (size_t i = first; i < nees_sum.size(); ++i) {
    const double anees = nees_sum[i] / runs;
    mean += anees;
    if (anees >= lo && anees <= hi) ++inside;
  }
  const size_t n = nees_sum.size() - first;
  mean /= n;
  std::printf("ANEES mean %.3f, bounds [%.3f, %.3f], %zu/%zu frames inside\n", mean, lo, hi, inside,
              n);
  EXPECT_GE(mean, lo);
  EXPECT_LE(mean, hi);
  EXPECT_GE(static_cast<double>(inside) / n, 0.85);
}

// ---------------------------------------------------------------------------------------
// Full loop in computer_center_60x20 without ids: accuracy and no duplicate landmarks
// ---------------------------------------------------------------------------------------
TEST(SlamLoop, ComputerCenterLoopWithoutIdsMeetsAccuracy) {
  LoopSimConfig sc;
  sc.seed = 7;
  LoopSimulation sim(sc);
  const auto steps = sim.run();
  EkfConfig cfg;
  cfg.sigma_v = sc.sigma_v;
  EkfSlam ekf(cfg);
  ekf.reset(sim.startPose());
  size_t rejected = 0, obs = 0;
  for (size_t k = 1; k < steps.size(); ++k) {
    ekf.predict(steps[k].ds, steps[k].dtheta, steps[k].dt);
    if (!steps[k].has_frame) continue;
    const auto r = ekf.processObservations(steps[k].observations);
    rejected += r.rejected;
    obs += steps[k].observations.size();
  }
  const MapErrors e = compareMaps(ekf.landmarks(), sim.landmarks(), false);
  const Eigen::Vector3d final_truth = steps.back().true_pose;
  const double pose_err = (ekf.pose().head<2>() - final_truth.head<2>()).norm();
  std::printf(
      "landmarks %zu (true %zu), matched %zu, unmatched %zu, dup %zu, rmse %.4f m, "
      "sqrt(mean tr P) %.4f, final pose err %.4f m, rejected %zu/%zu\n",
      ekf.numLandmarks(), sim.landmarks().size(), e.matched, e.unmatched, e.duplicates,
      e.landmark_rmse, std::sqrt(e.mean_trace_cov), pose_err, rejected, obs);
  EXPECT_LE(e.landmark_rmse, 0.05);
  EXPECT_LE(pose_err, 0.10);
  EXPECT_EQ(e.unmatched, 0u);
  EXPECT_LE(e.duplicates, 1u);
  // The error agrees with the filter's own uncertainty (3 sigma of the mean trace).
  EXPECT_LE(e.landmark_rmse, 3.0 * std::sqrt(e.mean_trace_cov));
  EXPECT_LE(static_cast<double>(rejected) / obs, 0.05);
  EXPECT_TRUE(ekf.checkCovariance(false));
}

// ---------------------------------------------------------------------------------------
// Localization-only mode
// ---------------------------------------------------------------------------------------
namespace {
struct LocalizationRun {
  double max_err = 0, final_err = 0, odom_err = 0, mean_nees = 0;
  int frames = 0, matched = 0, added = 0;
  size_t map_size = 0;
};

// Localization-only run on the simulated loop against the true landmarks perturbed by
// map_sigma (and declared with that covariance, or 1 mm when exact).
LocalizationRun runLocalization(double map_sigma) {
  LoopSimConfig sc;
  sc.seed = 21;
  sc.sigma_v = 0.02;  // poor odometry: without the map the robot would drift by metres
  LoopSimulation sim(sc);
  const auto steps = sim.run();
  std::vector<MapLandmark> map = sim.landmarks();
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  const double declared = std::max(map_sigma, 1e-3);
  for (auto& l : map) {
    l.position += map_sigma * Eigen::Vector3d(n(rng), n(rng), n(rng));
    l.covariance = Eigen::Matrix3d::Identity() * declared * declared;
  }
  EkfConfig cfg;
  cfg.mode = Mode::kLocalization;
  cfg.sigma_v = sc.sigma_v;
  cfg.sigma_bearing = cfg.sigma_elevation = sc.sigma_bearing;
  cfg.sigma_range = sc.sigma_range;
  EkfSlam ekf(cfg);
  ekf.setKnownMap(map);
  ekf.reset(sim.startPose(), Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.02 * 0.02).asDiagonal());
  Eigen::Vector3d odom_only = sim.startPose();
  LocalizationRun out;
  double nees_sum = 0;
  for (size_t k = 1; k < steps.size(); ++k) {
    ekf.predict(steps[k].ds, steps[k].dtheta, steps[k].dt);
    odom_only = motionModel(odom_only, steps[k].ds, steps[k].dtheta);
    if (!steps[k].has_frame) continue;
    const auto r = ekf.processObservations(steps[k].observations);
    out.added += r.added;
    out.matched += r.matched;
    ++out.frames;
    out.max_err =
        std::max(out.max_err, (ekf.pose().head<2>() - steps[k].true_pose.head<2>()).norm());
    nees_sum += poseNees(steps[k].true_pose, ekf.pose(), ekf.poseCovariance());
  }
  out.odom_err = (odom_only.head<2>() - steps.back().true_pose.head<2>()).norm();
  out.final_err = (ekf.pose().head<2>() - steps.back().true_pose.head<2>()).norm();
  out.mean_nees = nees_sum / out.frames;
  out.map_size = ekf.numLandmarks();
  std::printf(
      "localization (map sigma %.3f): max err %.3f, final err %.3f, odometry-only err "
      "%.3f, mean NEES %.2f, matched %d in %d frames\n",
      map_sigma, out.max_err, out.final_err, out.odom_err, out.mean_nees, out.matched, out.frames);
  out.map_size = ekf.numLandmarks();
  return out;
}
}  // namespace

TEST(SlamLocalization, TracksRobotWithExactMapConsistently) {
  const LocalizationRun r = runLocalization(0.0);
  EXPECT_EQ(r.added, 0);
  EXPECT_LE(r.final_err, 0.05);
  EXPECT_LE(r.max_err, 0.10);
  // A consistent filter has E[NEES] = 3; allow 1.5x for the linearisation of a single run.
  EXPECT_LE(r.mean_nees, 4.5);
  EXPECT_GT(r.odom_err, 10 * r.final_err);
  EXPECT_GT(r.matched, 2 * r.frames);
}

TEST(SlamLocalization, TracksRobotWithNoisyMastersMap) {
  // A master's map with 1 cm landmark errors (its declared covariance): the pose error is of
  // the order of the map error. (NEES is not asserted: the map errors are constant in time,
  // which an estimator that does not estimate the map cannot whiten.)
  const LocalizationRun r = runLocalization(0.01);
  EXPECT_EQ(r.added, 0);
  EXPECT_LE(r.final_err, 0.10);
  EXPECT_LE(r.max_err, 0.10);
  EXPECT_GT(r.odom_err, 5 * r.final_err);
  EXPECT_GT(r.matched, 2 * r.frames);
}

TEST(SlamLocalization, UnknownLandmarksAreNotAdded) {
  EkfConfig cfg;
  cfg.mode = Mode::kLocalization;
  EkfSlam ekf(cfg);
  MapLandmark l;
  l.id = 42;
  l.landmark_class = kClassDoor;
  l.position = Eigen::Vector3d(3, 0, 1);
  l.covariance = Eigen::Matrix3d::Identity() * 1e-4;
  ekf.setKnownMap({l});
  ekf.reset(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 1e-2);
  const auto r = ekf.processObservations({obsOf(ekf.pose(), Eigen::Vector3d(3, 0, 1), kClassDoor),
                                          obsOf(ekf.pose(), Eigen::Vector3d(2, 3, 1), kClassDoor)});
  EXPECT_EQ(r.results[0].outcome, ObsOutcome::kMatched);
  EXPECT_EQ(r.results[0].landmark_id, 42u);
  EXPECT_EQ(r.results[1].outcome, ObsOutcome::kNoMatch);
  EXPECT_EQ(ekf.numLandmarks(), 1u);
  EXPECT_EQ(ekf.stateDim(), 3u);
}

// ---------------------------------------------------------------------------------------
// Data association
// ---------------------------------------------------------------------------------------
TEST(SlamAssociation, AmbiguousMatchRejectedWrongClassNotMatched) {
  EkfConfig cfg;
  cfg.max_misses = 0;
  EkfSlam ekf(cfg);
  ekf.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-4, 1e-4, 1e-5).asDiagonal());
  // Two doors 15 cm apart, both well inside each other's gate.
  const Eigen::Vector3d a(4, 0.075, 1), b(4, -0.075, 1);
  ekf.loadMapIntoState({MapLandmark{1, kClassDoor, a, Eigen::Matrix3d::Identity() * 0.01, 3},
                        MapLandmark{2, kClassDoor, b, Eigen::Matrix3d::Identity() * 0.01, 3},
                        MapLandmark{3, kClassExtinguisher, Eigen::Vector3d(4, 2, 0.8),
                                    Eigen::Matrix3d::Identity() * 1e-4, 3}});
  const auto before = ekf.state();
  // Midway between the doors: ambiguous, rejected, state unchanged.
  auto r = ekf.processObservations({obsOf(ekf.pose(), Eigen::Vector3d(4, 0, 1), kClassDoor)});
  EXPECT_EQ(r.results[0].outcome, ObsOutcome::kAmbiguous);
  EXPECT_EQ((ekf.state() - before).norm(), 0.0);
  EXPECT_EQ(ekf.numLandmarks(), 3u);
  // An extinguisher seen exactly where door 1 is: not matched to the door; it is far from the
  // only extinguisher, so it becomes a new landmark of its own class.
  r = ekf.processObservations({obsOf(ekf.pose(), a, kClassExtinguisher)});
  EXPECT_EQ(r.results[0].outcome, ObsOutcome::kNewLandmark);
  EXPECT_NE(r.results[0].landmark_id, 1u);
  EXPECT_EQ(ekf.numLandmarks(), 4u);
  EXPECT_EQ(ekf.landmark(3).landmark_class, kClassExtinguisher);
  // A door near door 1 only: matched to door 1.
  r = ekf.processObservations({obsOf(ekf.pose(), Eigen::Vector3d(4.0, 0.3, 1.0), kClassDoor)});
  EXPECT_EQ(r.results[0].outcome, ObsOutcome::kMatched);
  EXPECT_EQ(r.results[0].landmark_id, 1u);
  // Two observations of one landmark in one frame: the second is a duplicate.
  r = ekf.processObservations(
      {obsOf(ekf.pose(), Eigen::Vector3d(4, 2, 0.8), kClassExtinguisher),
       obsOf(ekf.pose(), Eigen::Vector3d(4, 2.01, 0.8), kClassExtinguisher)});
  EXPECT_EQ(r.results[0].outcome, ObsOutcome::kMatched);
  EXPECT_EQ(r.results[1].outcome, ObsOutcome::kDuplicate);
}

TEST(SlamAssociation, KnownIdMatchesAndGrossOutlierRejected) {
  EkfConfig cfg;
  cfg.max_misses = 0;
  EkfSlam ekf(cfg);
  ekf.reset(Eigen::Vector3d::Zero());
  auto r = ekf.processObservations(
      {obsOf(ekf.pose(), Eigen::Vector3d(3, 1, 1), kClassDoor, Eigen::Vector3d::Zero(), 77)});
  ASSERT_EQ(r.results[0].outcome, ObsOutcome::kNewLandmark);
  EXPECT_EQ(r.results[0].landmark_id, 77u);
  r = ekf.processObservations(
      {obsOf(ekf.pose(), Eigen::Vector3d(3.01, 1, 1), kClassDoor, Eigen::Vector3d::Zero(), 77)});
  EXPECT_EQ(r.results[0].outcome, ObsOutcome::kMatched);
  r = ekf.processObservations(
      {obsOf(ekf.pose(), Eigen::Vector3d(5, -2, 1), kClassDoor, Eigen::Vector3d::Zero(), 77)});
  EXPECT_EQ(r.results[0].outcome, ObsOutcome::kNoMatch);
  EXPECT_EQ(ekf.numLandmarks(), 1u);
}

TEST(SlamAssociation, LandmarkFailingToBeReobservedIsDeleted) {
  EkfConfig cfg;
  cfg.max_misses = 4;
  EkfSlam ekf(cfg);
  ekf.reset(Eigen::Vector3d::Zero());
  const Eigen::Vector3d real(4, 0.5, 1), spurious(3, -0.3, 1.1);
  ekf.processObservations(
      {obsOf(ekf.pose(), real, kClassDoor), obsOf(ekf.pose(), spurious, kClassPoint)});
  ASSERT_EQ(ekf.numLandmarks(), 2u);
  for (int i = 0; i < 3; ++i) ekf.processObservations({obsOf(ekf.pose(), real, kClassDoor)});
  EXPECT_EQ(ekf.numLandmarks(), 2u);  // 3 misses < 4
  const auto r = ekf.processObservations({obsOf(ekf.pose(), real, kClassDoor)});
  EXPECT_EQ(r.deleted, 1);
  ASSERT_EQ(ekf.numLandmarks(), 1u);
  EXPECT_EQ(ekf.landmark(0).landmark_class, kClassDoor);
  EXPECT_GE(minEigen(ekf.covariance()), -1e-12);
  // A landmark out of the field of view is never penalised.
  ekf.addLandmark(obsOf(ekf.pose(), Eigen::Vector3d(-3, 0, 1), kClassPoint));
  for (int i = 0; i < 10; ++i) ekf.processObservations({obsOf(ekf.pose(), real, kClassDoor)});
  EXPECT_EQ(ekf.numLandmarks(), 2u);
}

// ---------------------------------------------------------------------------------------
// Bad input and health
// ---------------------------------------------------------------------------------------
TEST(SlamRobustness, InvalidObservationsRejectedWithReason) {
  EkfSlam ekf;
  ekf.reset(Eigen::Vector3d::Zero());
  Observation nan = obsOf(ekf.pose(), Eigen::Vector3d(3, 0, 1), kClassDoor);
  nan.z(1) = std::nan("");
  Observation neg = obsOf(ekf.pose(), Eigen::Vector3d(3, 0, 1), kClassDoor);
  neg.z(0) = -1;
  Observation unknown = obsOf(ekf.pose(), Eigen::Vector3d(3, 0, 1), kClassUnknown);
  Observation robot = obsOf(ekf.pose(), Eigen::Vector3d(3, 0, 1), kClassRobot);
  const auto r = ekf.processObservations({nan, neg, unknown, robot});
  for (const auto& o : r.results) {
    EXPECT_EQ(o.outcome, ObsOutcome::kInvalid);
    EXPECT_FALSE(o.reason.empty());
  }
  EXPECT_EQ(r.rejected, 4);
  EXPECT_EQ(ekf.numLandmarks(), 0u);
  ekf.predict(std::nan(""), 0, 0.1);  // ignored, reported
  EXPECT_TRUE(ekf.pose().allFinite());
  EXPECT_FALSE(ekf.health().last_error.empty());
}

TEST(SlamRobustness, NonPositiveInnovationReportedAndRecovered) {
  EkfConfig cfg;
  cfg.max_misses = 0;
  EkfSlam ekf(cfg);
  ekf.reset(Eigen::Vector3d::Zero());
  ekf.loadMapIntoState({MapLandmark{1, kClassDoor, Eigen::Vector3d(3, 0, 1),
                                    Eigen::Matrix3d::Identity() * 1e-4, 5}});
  // A corrupted robot covariance (negative definite) makes S = H P H^T + R indefinite.
  const Eigen::Matrix3d broken = -Eigen::Matrix3d::Identity();
  ekf.setPose(ekf.pose(), &broken);
  const auto r = ekf.processObservations(
      {obsOf(ekf.pose(), Eigen::Vector3d(3.01, 0, 1), kClassDoor, Eigen::Vector3d::Zero(), 1)});
  EXPECT_GE(ekf.health().innovation_not_pd, 1u);          // reported
  EXPECT_GE(ekf.health().covariance_repairs, 1u);         // P repaired ...
  EXPECT_EQ(r.results[0].outcome, ObsOutcome::kMatched);  // ... and the update retried
  EXPECT_TRUE(ekf.pose().allFinite());
  EXPECT_TRUE(ekf.checkCovariance(false));
  // A broken measurement covariance is refused as invalid input.
  Observation bad =
      obsOf(ekf.pose(), Eigen::Vector3d(3, 0, 1), kClassDoor, Eigen::Vector3d::Zero(), 1);
  bad.R = -Eigen::Matrix3d::Identity() * 1e-4;
  const auto r2 = ekf.processObservations({bad});
  EXPECT_EQ(r2.results[0].outcome, ObsOutcome::kInvalid);
}

TEST(SlamRobustness, NonPsdCovarianceDetectedAndRepaired) {
  EkfSlam ekf;
  ekf.reset(Eigen::Vector3d::Zero());
  ekf.addLandmark(obsOf(ekf.pose(), Eigen::Vector3d(3, 0, 1), kClassDoor));
  Eigen::Matrix3d bad;
  bad << 0.01, 0.02, 0, 0.02, 0.01, 0, 0, 0, 0.01;  // eigenvalue -0.01
  ekf.setPose(ekf.pose(), &bad);
  EXPECT_FALSE(ekf.checkCovariance(true));
  EXPECT_EQ(ekf.health().covariance_repairs, 1u);
  EXPECT_TRUE(ekf.checkCovariance(false));
  EXPECT_GE(minEigen(ekf.covariance()), -1e-12);
}

// ---------------------------------------------------------------------------------------
// Map files
// ---------------------------------------------------------------------------------------
TEST(SlamMapIo, RoundTripAndErrors) {
  std::vector<MapLandmark> map = {
      {3, kClassDoor, Eigen::Vector3d(1.5, -2.25, 1.0), Eigen::Matrix3d::Identity() * 1e-3, 7},
      {9, kClassExtinguisher, Eigen::Vector3d(10, 4, 0.6), Eigen::Matrix3d::Identity() * 2e-3, 2}};
  map[0].covariance(0, 1) = map[0].covariance(1, 0) = 1e-4;
  const std::string path = ::testing::TempDir() + "slam_map_test.yaml";
  std::string err, frame;
  ASSERT_TRUE(saveMapYaml(path, map, "map", &err)) << err;
  std::vector<MapLandmark> back;
  ASSERT_TRUE(loadMapYaml(path, &back, &frame, &err)) << err;
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(frame, "map");
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].id, map[i].id);
    EXPECT_EQ(back[i].landmark_class, map[i].landmark_class);
    EXPECT_LE((back[i].position - map[i].position).norm(), 1e-9);
    EXPECT_LE((back[i].covariance - map[i].covariance).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(back[i].times_observed, map[i].times_observed);
  }
  EXPECT_FALSE(loadMapYaml("/nonexistent/map.yaml", &back, &frame, &err));
  EXPECT_NE(err.find("/nonexistent/map.yaml"), std::string::npos);
  {
    std::ofstream f(path);
    f << "landmarks:\n  - {id: 1, class: 1, position: [1, 2]}\n";
  }
  EXPECT_FALSE(loadMapYaml(path, &back, &frame, &err));
  EXPECT_NE(err.find("position"), std::string::npos);
  {
    std::ofstream f(path);
    f << "landmarks:\n  - {id: 1, class: 9, position: [1, 2, 3]}\n";
  }
  EXPECT_FALSE(loadMapYaml(path, &back, &frame, &err));
  EXPECT_NE(err.find("class"), std::string::npos);
  EXPECT_FALSE(saveMapYaml("/nonexistent/dir/m.yaml", map, "map", &err));
  std::remove(path.c_str());
}
