// OMPL's control::RRT and control::SST on the paper's oscillator (problems/oscillator.toml):
// x1' = x2, x2' = -w^2 x1 + u with w = 1, from (0, 0) towards the ball of radius 0.1 around
// (1, 1), state box [-2, 2]^2, u in [-3, 3], one control held for one step of dt = 0.1.
//
// The state is the paper's augmented z = (x1, x2, s) with s the accumulated energy
// (ds/dt = u^2 / 2), so SST's cost is the project's J = 1/2 ∫ u^2 dt (motionCost = s2 - s1);
// distances (nearest neighbours, SST's radii, the goal) use x alone, as the project's do.
//
// Propagators: `exact`, the closed-form zero-order-hold step (what the project's `exact`
// integrator computes), or `rk4`, OMPL's ODEBasicSolver (boost::odeint's runge_kutta4) with
// one step of dt (the project's `rk4` with steps = 1). `wall` is `exact` among the obstacle
// of problems/oscillator_obstacle.toml (the box x1 in [-0.1, 0.4], x2 in [0.3, 0.6], its
// open interior forbidden) at that file's checked instants t_k + j dt / 4, j = 1..4: the
// propagation step is dt / 4 and a control is held for exactly 4 of them, so
// propagateWhileValid checks the state at each of those instants and control::RRT and SST
// keep a motion only when all four are valid (the project rejects the child likewise).
//
// Every run does exactly ITERATIONS iterations of the planner's loop (a termination
// condition that counts them): the RRT's goal records the best path cost it sees but never
// reports success, so control::RRT does not stop at its first solution (the project's
// planners are run with stop_at_first = false).
//
// usage: oscillator_ompl rrt|sst exact|rk4|wall ITERATIONS REPEATS
// prints one line of key=value pairs: the best and the median per-run wall and on-CPU
// (CLOCK_THREAD_CPUTIME_ID) times over REPEATS runs, the nodes (PlannerData vertices) and
// the best cost in the goal ball of the last run.

#include <ompl/base/Goal.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/control/ODESolver.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace {

constexpr double kOmega = 1.0;
constexpr double kDt = 0.1;
constexpr double kStateMin = -2.0, kStateMax = 2.0;
constexpr double kUMin = -3.0, kUMax = 3.0;
constexpr double kGoal[2] = {1.0, 1.0};
constexpr double kGoalTol = 0.1;
// problems/oscillator_obstacle.toml's wall and checks per step.
constexpr double kWallMin[2] = {-0.1, 0.3}, kWallMax[2] = {0.4, 0.6};
constexpr int kChecksPerStep = 4;

using Vec = ob::RealVectorStateSpace::StateType;

/// (x1, x2, s) with the distance of x alone.
class EnergyAugmentedSpace : public ob::RealVectorStateSpace {
public:
    EnergyAugmentedSpace() : ob::RealVectorStateSpace(3) {}
    double distance(const ob::State *a, const ob::State *b) const override {
        const double *p = a->as<Vec>()->values, *q = b->as<Vec>()->values;
        return std::hypot(p[0] - q[0], p[1] - q[1]);
    }
};

/// The exact zero-order-hold step of the oscillator and of s.
class ExactPropagator : public oc::StatePropagator {
public:
    explicit ExactPropagator(const oc::SpaceInformationPtr &si) : oc::StatePropagator(si) {}
    void propagate(const ob::State *from, const oc::Control *control, double duration,
                   ob::State *to) const override {
        const double *x = from->as<Vec>()->values;
        const double u = control->as<oc::RealVectorControlSpace::ControlType>()->values[0];
        if (duration != cached_) {
            cached_ = duration;
            c_ = std::cos(kOmega * duration);
            s_ = std::sin(kOmega * duration);
        }
        double *y = to->as<Vec>()->values;
        const double x1 = x[0], x2 = x[1];
        y[0] = c_ * x1 + s_ / kOmega * x2 + u * (1.0 - c_) / (kOmega * kOmega);
        y[1] = -kOmega * s_ * x1 + c_ * x2 + u * s_ / kOmega;
        y[2] = x[2] + 0.5 * u * u * duration;
    }

private:
    mutable double cached_ = std::numeric_limits<double>::quiet_NaN();
    mutable double c_ = 1.0, s_ = 0.0;
};

void oscillatorOde(const oc::ODESolver::StateType &q, const oc::Control *control,
                   oc::ODESolver::StateType &qdot) {
    const double u = control->as<oc::RealVectorControlSpace::ControlType>()->values[0];
    qdot.resize(q.size());
    qdot[0] = q[1];
    qdot[1] = -kOmega * kOmega * q[0] + u;
    qdot[2] = 0.5 * u * u;
}

double goalDistance(const ob::State *st) {
    const double *x = st->as<Vec>()->values;
    return std::hypot(x[0] - kGoal[0], x[1] - kGoal[1]);
}

/// The goal ball.
class BallGoal : public ob::GoalRegion {
public:
    explicit BallGoal(const ob::SpaceInformationPtr &si) : ob::GoalRegion(si) {
        setThreshold(kGoalTol);
    }
    double distanceGoal(const ob::State *st) const override { return goalDistance(st); }
};

/// The goal ball that records the cheapest state inside it and never reports success, so
/// control::RRT runs all its iterations as the project's planner does.
class RecordingBallGoal : public BallGoal {
public:
    using BallGoal::BallGoal;
    bool isSatisfied(const ob::State *st, double *distance) const override {
        const double d = goalDistance(st);
        if (distance != nullptr)
            *distance = d;
        if (d <= kGoalTol)
            best = std::min(best, st->as<Vec>()->values[2]);
        return false;
    }
    mutable double best = std::numeric_limits<double>::infinity();
};

/// J = s(T) - s(0).
class EnergyObjective : public ob::OptimizationObjective {
public:
    explicit EnergyObjective(const ob::SpaceInformationPtr &si) : ob::OptimizationObjective(si) {
        description_ = "control energy (the augmented coordinate s)";
    }
    ob::Cost stateCost(const ob::State *) const override { return identityCost(); }
    ob::Cost motionCost(const ob::State *a, const ob::State *b) const override {
        return ob::Cost(b->as<Vec>()->values[2] - a->as<Vec>()->values[2]);
    }
};

double threadCpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

int usage() {
    std::fprintf(stderr, "usage: oscillator_ompl rrt|sst exact|rk4|wall ITERATIONS REPEATS\n");
    return 2;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc != 5)
        return usage();
    const std::string planner_name = argv[1], propagator = argv[2];
    const long iterations = std::atol(argv[3]), repeats = std::atol(argv[4]);
    if ((planner_name != "rrt" && planner_name != "sst") ||
        (propagator != "exact" && propagator != "rk4" && propagator != "wall") ||
        iterations <= 0 || repeats <= 0)
        return usage();
    const bool wall = propagator == "wall";
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(1);

    auto space = std::make_shared<EnergyAugmentedSpace>();
    ob::RealVectorBounds bounds(3);
    bounds.setLow(0, kStateMin);
    bounds.setHigh(0, kStateMax);
    bounds.setLow(1, kStateMin);
    bounds.setHigh(1, kStateMax);
    bounds.setLow(2, 0.0);  // s: sampled but never measured (distances use x alone)
    bounds.setHigh(2, 1e6);
    space->setBounds(bounds);
    auto controls = std::make_shared<oc::RealVectorControlSpace>(space, 1);
    ob::RealVectorBounds ubounds(1);
    ubounds.setLow(kUMin);
    ubounds.setHigh(kUMax);
    controls->setBounds(ubounds);

    auto si = std::make_shared<oc::SpaceInformation>(space, controls);
    si->setStateValidityChecker([wall](const ob::State *st) {
        const double *x = st->as<Vec>()->values;
        const bool in_box =
            x[0] >= kStateMin && x[0] <= kStateMax && x[1] >= kStateMin && x[1] <= kStateMax;
        const bool in_wall = wall && x[0] > kWallMin[0] && x[0] < kWallMax[0] &&
                             x[1] > kWallMin[1] && x[1] < kWallMax[1];
        return in_box && !in_wall;
    });
    if (propagator == "exact" || wall) {
        si->setStatePropagator(std::make_shared<ExactPropagator>(si));
    } else {
        auto ode = std::make_shared<oc::ODEBasicSolver<>>(si, &oscillatorOde, kDt);
        si->setStatePropagator(oc::ODESolver::getStatePropagator(ode));
    }
    if (wall) {
        si->setPropagationStepSize(kDt / kChecksPerStep);
        si->setMinMaxControlDuration(kChecksPerStep, kChecksPerStep);
    } else {
        si->setPropagationStepSize(kDt);
        si->setMinMaxControlDuration(1, 1);
    }
    si->setup();

    std::vector<double> walls, cpus;
    unsigned nodes = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (long r = 0; r < repeats; ++r) {
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> start(space);
        start[0] = 0.0;
        start[1] = 0.0;
        start[2] = 0.0;
        pdef->addStartState(start);
        std::shared_ptr<RecordingBallGoal> recording;
        ob::PlannerPtr planner;
        if (planner_name == "rrt") {
            recording = std::make_shared<RecordingBallGoal>(si);
            pdef->setGoal(recording);
            auto rrt = std::make_shared<oc::RRT>(si);
            rrt->setGoalBias(0.0);
            planner = rrt;
        } else {
            pdef->setGoal(std::make_shared<BallGoal>(si));
            pdef->setOptimizationObjective(std::make_shared<EnergyObjective>(si));
            auto sst = std::make_shared<oc::SST>(si);
            sst->setGoalBias(0.0);
            sst->setSelectionRadius(0.2);
            sst->setPruningRadius(0.1);
            planner = sst;
        }
        planner->setProblemDefinition(pdef);
        planner->setup();
        long count = 0;
        ob::PlannerTerminationCondition ptc([&count, iterations] { return count++ >= iterations; });
        const double c0 = threadCpuSeconds();
        const auto t0 = std::chrono::steady_clock::now();
        planner->solve(ptc);
        const auto t1 = std::chrono::steady_clock::now();
        const double c1 = threadCpuSeconds();
        walls.push_back(std::chrono::duration<double>(t1 - t0).count());
        cpus.push_back(c1 - c0);
        if (r + 1 < repeats)
            continue;
        ob::PlannerData data(si);
        planner->getPlannerData(data);
        nodes = data.numVertices();
        if (recording) {
            best_cost = recording->best;
        } else if (pdef->hasExactSolution()) {
            const auto *path = pdef->getSolutionPath()->as<oc::PathControl>();
            best_cost = path->getState(path->getStateCount() - 1)->as<Vec>()->values[2];
        }
    }
    std::printf(
        "side=ompl planner=%s propagator=%s iterations=%ld repeats=%ld nodes=%u best_J=%.4f "
        "best_wall_s=%.6e median_wall_s=%.6e best_cpu_s=%.6e median_cpu_s=%.6e\n",
        planner_name.c_str(), propagator.c_str(), iterations, repeats, nodes, best_cost,
        *std::min_element(walls.begin(), walls.end()), median(walls),
        *std::min_element(cpus.begin(), cpus.end()), median(cpus));
    return 0;
}
