// OMPL's control::RRT and control::SST on the forest (problems/double_integrator_2d_forest.toml):
// the planar double integrator x'' = ax, y'' = ay, state (x, y, vx, vy) in the box
// [-10, 10]^2 x [-3, 3]^2, controls ax, ay in [-1, 1], one control held for one step of dt = 1,
// from rest at the origin towards the ball of radius 0.5 around (9, 9, 0, 0), among the five
// rectangles of the SST paper's point-robot scene (their open interiors in (x, y) forbidden),
// with the time-energy cost J = ∫ (1 + |u|^2 / 2) dt (time_weight = 1).
//
// The state is augmented with the accumulated cost s (SST's motionCost = s2 - s1) and with the
// phase j of the checked instant (0 at a knot); distances (nearest neighbours, SST's radii,
// the goal) use (x, y, vx, vy) alone, as the project's do. The propagator is the exact
// zero-order-hold step (x += vx t + ax t^2 / 2, vx += ax t, the same for y), with a step of
// dt / 8 and a control held for exactly 8 of them, so propagateWhileValid checks the state at
// the file's checked instants t_k + j dt / 8, j = 1..8, and control::RRT and SST keep a motion
// only when all eight are valid (as bench/ompl/oscillator.cpp's `wall`). The validity checker
// rejects a state inside a rectangle at every instant and a state outside the state box at a
// knot only (phase 0): the project's rule (the box at the knot, the obstacles at the checked
// instants). It counts its rejections (one per discarded motion, as propagateWhileValid stops
// at the first invalid state): `rejected_box` and `rejected_collision` of the last run.
//
// Every run does exactly ITERATIONS iterations of the planner's loop, as in oscillator.cpp.
//
// usage: forest_ompl rrt|sst forest ITERATIONS REPEATS
//        forest_ompl verdicts FILE   (the lines of `peer_forest verdicts N`: x y vx vy ax ay
//                                     verdict; replays each step through propagateWhileValid
//                                     and counts the steps OMPL keeps and the project rejects
//                                     or the reverse, `differ`, and the steps both reject for
//                                     different reasons, `reason_differs`: OMPL stops at the
//                                     first invalid instant, the project checks the knot's box
//                                     first; exit status 1 when differ > 0)
// prints one line of key=value pairs: the best and the median per-run wall and on-CPU
// (CLOCK_THREAD_CPUTIME_ID) times over REPEATS runs, the nodes (PlannerData vertices), the
// best cost in the goal ball and the rejections of the last run.

#include <ompl/base/Goal.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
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
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace {

constexpr double kDt = 1.0;
constexpr double kPosMin = -10.0, kPosMax = 10.0;
constexpr double kVelMin = -3.0, kVelMax = 3.0;
constexpr double kUMin = -1.0, kUMax = 1.0;
constexpr double kGoal[4] = {9.0, 9.0, 0.0, 0.0};
constexpr double kGoalTol = 0.5;
constexpr double kTimeWeight = 1.0;
constexpr int kChecksPerStep = 8;
// The rectangles (x_min, y_min, x_max, y_max) of the problem file.
constexpr double kRects[5][4] = {
    {1.0, -1.5, 5.0, 9.5},  {-8.0, 4.25, -1.0, 5.75}, {5.0, 3.5, 9.0, 4.5},
    {-8.5, -7.5, -3.5, -2.5}, {5.0, -8.5, 9.0, -4.5},
};
// State layout: x, y, vx, vy, s (accumulated cost), phase (checked instant within the step).
constexpr unsigned kS = 4, kPhase = 5;

using Vec = ob::RealVectorStateSpace::StateType;

/// (x, y, vx, vy, s, phase) with the distance of (x, y, vx, vy) alone.
class ForestSpace : public ob::RealVectorStateSpace {
public:
    ForestSpace() : ob::RealVectorStateSpace(6) {}
    double distance(const ob::State *a, const ob::State *b) const override {
        const double *p = a->as<Vec>()->values, *q = b->as<Vec>()->values;
        const double d0 = p[0] - q[0], d1 = p[1] - q[1], d2 = p[2] - q[2], d3 = p[3] - q[3];
        return std::sqrt(d0 * d0 + d1 * d1 + d2 * d2 + d3 * d3);
    }
};

/// The exact zero-order-hold step of the double integrator, of s and of the phase.
class ExactPropagator : public oc::StatePropagator {
public:
    explicit ExactPropagator(const oc::SpaceInformationPtr &si) : oc::StatePropagator(si) {}
    void propagate(const ob::State *from, const oc::Control *control, double t,
                   ob::State *to) const override {
        const double *x = from->as<Vec>()->values;
        const double *u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
        double *y = to->as<Vec>()->values;
        const double half_t2 = 0.5 * t * t;
        y[0] = x[0] + x[2] * t + u[0] * half_t2;
        y[1] = x[1] + x[3] * t + u[1] * half_t2;
        y[2] = x[2] + u[0] * t;
        y[3] = x[3] + u[1] * t;
        y[kS] = x[kS] + (kTimeWeight + 0.5 * (u[0] * u[0] + u[1] * u[1])) * t;
        const double phase = x[kPhase] + 1.0;
        y[kPhase] = phase >= kChecksPerStep ? 0.0 : phase;
    }
};

bool inRectangle(const double *x) {
    for (const auto &r : kRects)
        if (x[0] > r[0] && x[0] < r[2] && x[1] > r[1] && x[1] < r[3])
            return true;
    return false;
}

bool inStateBox(const double *x) {
    return x[0] >= kPosMin && x[0] <= kPosMax && x[1] >= kPosMin && x[1] <= kPosMax &&
           x[2] >= kVelMin && x[2] <= kVelMax && x[3] >= kVelMin && x[3] <= kVelMax;
}

/// The obstacles at every checked instant, the state box at the knots; counts its rejections.
struct Validity {
    long rejected_box = 0, rejected_collision = 0;
    int last = 0;  // the last verdict: 0 valid, 1 the box at a knot, 2 an obstacle
    bool operator()(const ob::State *st) {
        const double *x = st->as<Vec>()->values;
        if (x[kPhase] == 0.0 && !inStateBox(x)) {
            ++rejected_box;
            last = 1;
            return false;
        }
        if (inRectangle(x)) {
            ++rejected_collision;
            last = 2;
            return false;
        }
        last = 0;
        return true;
    }
};

double goalDistance(const ob::State *st) {
    const double *x = st->as<Vec>()->values;
    double d = 0.0;
    for (int i = 0; i < 4; ++i)
        d += (x[i] - kGoal[i]) * (x[i] - kGoal[i]);
    return std::sqrt(d);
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
            best = std::min(best, st->as<Vec>()->values[kS]);
        return false;
    }
    mutable double best = std::numeric_limits<double>::infinity();
};

/// J = s(T) - s(0).
class CostObjective : public ob::OptimizationObjective {
public:
    explicit CostObjective(const ob::SpaceInformationPtr &si) : ob::OptimizationObjective(si) {
        description_ = "time-energy cost (the augmented coordinate s)";
    }
    ob::Cost stateCost(const ob::State *) const override { return identityCost(); }
    ob::Cost motionCost(const ob::State *a, const ob::State *b) const override {
        return ob::Cost(b->as<Vec>()->values[kS] - a->as<Vec>()->values[kS]);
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
    std::fprintf(stderr,
                 "usage: forest_ompl rrt|sst forest ITERATIONS REPEATS | forest_ompl verdicts "
                 "FILE\n");
    return 2;
}

/// Replays the steps of `peer_forest verdicts N` and counts the disagreements.
int replayVerdicts(const oc::SpaceInformationPtr &si, const std::shared_ptr<Validity> &validity,
                   const char *file) {
    std::ifstream in(file);
    if (!in) {
        std::fprintf(stderr, "cannot read %s\n", file);
        return 2;
    }
    ob::State *from = si->allocState(), *to = si->allocState();
    oc::Control *control = si->allocControl();
    double *x = from->as<Vec>()->values;
    double *u = control->as<oc::RealVectorControlSpace::ControlType>()->values;
    long steps = 0, differ = 0, reason_differs = 0, counts[3] = {0, 0, 0};
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream fields(line);
        int project = -1;
        if (!(fields >> x[0] >> x[1] >> x[2] >> x[3] >> u[0] >> u[1] >> project))
            continue;
        x[kS] = 0.0;
        x[kPhase] = 0.0;
        validity->last = 0;
        const unsigned r = si->propagateWhileValid(from, control, kChecksPerStep, to);
        const int ompl = r == kChecksPerStep ? 0 : validity->last;
        ++steps;
        ++counts[ompl];
        if (ompl != 0 && project != 0 && ompl != project) {
            // Both reject: OMPL stops at the first invalid instant in time order, the project
            // checks the knot's box first (a step that leaves the box and hits a rectangle).
            ++reason_differs;
        } else if (ompl != project) {
            ++differ;
            if (differ <= 10)
                std::fprintf(stderr, "differs: %s (OMPL %d)\n", line.c_str(), ompl);
        }
    }
    si->freeState(from);
    si->freeState(to);
    si->freeControl(control);
    std::printf("side=ompl verdicts steps=%ld valid=%ld rejected_box=%ld rejected_collision=%ld "
                "differ=%ld reason_differs=%ld\n",
                steps, counts[0], counts[1], counts[2], differ, reason_differs);
    return differ == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char **argv) {
    const bool verdicts = argc == 3 && std::string(argv[1]) == "verdicts";
    if (argc != 5 && !verdicts)
        return usage();
    const std::string planner_name = argv[1];
    long iterations = 0, repeats = 0;
    if (!verdicts) {
        iterations = std::atol(argv[3]);
        repeats = std::atol(argv[4]);
        if ((planner_name != "rrt" && planner_name != "sst") || std::string(argv[2]) != "forest" ||
            iterations <= 0 || repeats <= 0)
            return usage();
    }
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(1);

    auto space = std::make_shared<ForestSpace>();
    ob::RealVectorBounds bounds(6);
    for (int i = 0; i < 2; ++i) {
        bounds.setLow(i, kPosMin);
        bounds.setHigh(i, kPosMax);
        bounds.setLow(2 + i, kVelMin);
        bounds.setHigh(2 + i, kVelMax);
    }
    bounds.setLow(kS, 0.0);  // s and the phase: sampled but never measured
    bounds.setHigh(kS, 1e6);
    bounds.setLow(kPhase, 0.0);
    bounds.setHigh(kPhase, kChecksPerStep);
    space->setBounds(bounds);
    auto controls = std::make_shared<oc::RealVectorControlSpace>(space, 2);
    ob::RealVectorBounds ubounds(2);
    ubounds.setLow(kUMin);
    ubounds.setHigh(kUMax);
    controls->setBounds(ubounds);

    auto si = std::make_shared<oc::SpaceInformation>(space, controls);
    auto validity = std::make_shared<Validity>();
    si->setStateValidityChecker([validity](const ob::State *st) { return (*validity)(st); });
    si->setStatePropagator(std::make_shared<ExactPropagator>(si));
    si->setPropagationStepSize(kDt / kChecksPerStep);
    si->setMinMaxControlDuration(kChecksPerStep, kChecksPerStep);
    si->setup();
    if (verdicts)
        return replayVerdicts(si, validity, argv[2]);

    std::vector<double> walls, cpus;
    unsigned nodes = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (long r = 0; r < repeats; ++r) {
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        ob::ScopedState<> start(space);
        for (unsigned i = 0; i < 6; ++i)
            start[i] = 0.0;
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
            pdef->setOptimizationObjective(std::make_shared<CostObjective>(si));
            auto sst = std::make_shared<oc::SST>(si);
            sst->setGoalBias(0.0);
            sst->setSelectionRadius(1.0);
            sst->setPruningRadius(0.3);
            planner = sst;
        }
        planner->setProblemDefinition(pdef);
        planner->setup();
        validity->rejected_box = validity->rejected_collision = 0;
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
            best_cost = path->getState(path->getStateCount() - 1)->as<Vec>()->values[kS];
        }
    }
    std::printf(
        "side=ompl planner=%s propagator=forest iterations=%ld repeats=%ld nodes=%u best_J=%.4f "
        "best_wall_s=%.6e median_wall_s=%.6e best_cpu_s=%.6e median_cpu_s=%.6e "
        "rejected_box=%ld rejected_collision=%ld\n",
        planner_name.c_str(), iterations, repeats, nodes, best_cost,
        *std::min_element(walls.begin(), walls.end()), median(walls),
        *std::min_element(cpus.begin(), cpus.end()), median(cpus), validity->rejected_box,
        validity->rejected_collision);
    return 0;
}
