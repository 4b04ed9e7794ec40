#include "vpsc/view_search_worker.hpp"

#include <chrono>
#include <exception>
#include <stdexcept>

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace vpsc {

ViewSearch::ViewSearch(const RobotPair& pair, const Scene& scene, const ViewpointParams& params)
    : kin_(pair),
      collision_(kin_, scene),
      checker_(kin_, scene),
      sampler_(kin_, checker_, scene, params.sampler),
      planner_(scene, sampler_.shoulder_W(), params.sampler.reach_fraction * sampler_.cameraArmReach(),
               params.path),
      recovery_(pair, collision_, checker_, params.recovery) {}

ViewpointCandidate ViewSearch::candidate(const Eigen::VectorXd& theta, const Eigen::Vector3d* avoid,
                                         int num_avoid, bool use_path) {
  kin_.update(theta);
  if (use_path) planner_.update(kin_, kin_.p_W_camera);
  return sampler_.best(kin_, avoid, num_avoid, use_path ? &planner_ : nullptr);
}

void ViewSearch::buildLibrary(const Eigen::VectorXd& theta_manipulator, std::mt19937_64& rng) {
  recovery_.build(theta_manipulator, rng);
  library_manipulator_ = theta_manipulator;
}

void ViewSearch::buildLibraryIfMoved(const Eigen::VectorXd& theta_manipulator, std::mt19937_64& rng) {
  if (!recovery_.built() || (theta_manipulator - library_manipulator_).cwiseAbs().maxCoeff() > 0.05) {
    buildLibrary(theta_manipulator, rng);
  }
}

bool ViewSearch::plan(const Eigen::VectorXd& theta, unsigned long long avoided, std::mt19937_64& rng,
                      RecoveryPlan* out, const JointHistory* history) {
  return recovery_.plan(theta, avoided, rng, out, history);
}

ViewSearchWorker::ViewSearchWorker(const RobotPair& pair, const Scene& scene, const ViewpointParams& params,
                                   unsigned long seed, Threading threading)
    : search_(pair, scene, params), use_path_(params.path_enabled), rng_(seed) {
  if (threading == Threading::kSynchronous) return;
  thread_ = std::thread([this] { loop(); });
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return started_; });  // the thread has set its priority
}

bool ViewSearchWorker::lowPriority() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return low_priority_;
}

ViewSearchWorker::~ViewSearchWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool ViewSearchWorker::request(Job job, const Eigen::VectorXd& theta, const ArbiterOutput& out,
                               const std::vector<CameraPosture>& history) {
  if (job == Job::kNone) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  if (job_ != Job::kNone || ready_) return false;
  job_ = job;
  theta_ = theta;
  num_avoid_ = std::min(out.num_avoid, ArbiterOutput::kMaxAvoid);
  for (int i = 0; i < num_avoid_; ++i) avoid_[i] = out.avoid_W[i];
  avoided_postures_ = out.avoided_postures;
  history_ = history;
  if (!thread_.joinable()) {  // synchronous: the answer is ready when request() returns
    result_ = runJob(job);
    ready_ = true;
    job_ = Job::kNone;
    return true;
  }
  cv_.notify_all();
  return true;
}

bool ViewSearchWorker::poll(Result* out) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!ready_) return false;
  *out = result_;
  ready_ = false;
  return true;
}

bool ViewSearchWorker::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return job_ != Job::kNone;
}

void ViewSearchWorker::startEpisode(unsigned long seed) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (job_ != Job::kNone) throw std::logic_error("ViewSearchWorker::startEpisode: a job is running");
  search_.recovery().resetEpisode();
  rng_.seed(seed);
  ready_ = false;
}

ViewSearch& ViewSearchWorker::search() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (job_ != Job::kNone) throw std::logic_error("ViewSearchWorker::search: a job is running");
  return search_;
}

ViewSearchWorker::Result ViewSearchWorker::runJob(Job job) {
  const auto t0 = std::chrono::steady_clock::now();
  Result r;
  r.kind = job;
  try {
    if (job == Job::kCandidate) {
      r.candidate = search_.candidate(theta_, avoid_, num_avoid_, use_path_);
    } else {
      search_.buildLibraryIfMoved(theta_.head(search_.pair().manipulatorDof()), rng_);
      history_log_.reset();
      for (const CameraPosture& q : history_) history_log_.record(q);
      search_.plan(theta_, avoided_postures_, rng_, &r.plan, &history_log_);
    }
  } catch (const std::exception& e) {
    r.candidate = ViewpointCandidate();
    r.plan = RecoveryPlan();
    r.error = e.what();
  }
  r.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void ViewSearchWorker::loop() {
  bool lowered = false;
#if defined(__linux__)
  // Linux nice values are per thread.
  lowered = setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10) == 0;
#endif
  {
    std::lock_guard<std::mutex> lock(mutex_);
    low_priority_ = lowered;
    started_ = true;
  }
  cv_.notify_all();
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return stop_ || job_ != Job::kNone; });
      if (stop_) return;
      job = job_;
    }
    // The inputs are not written while job_ is set (request() refuses), so they are read without the lock.
    Result r = runJob(job);
    std::lock_guard<std::mutex> lock(mutex_);
    result_ = std::move(r);
    ready_ = true;
    job_ = Job::kNone;
  }
}

}  // namespace vpsc
