//! The planners besides the paper's, and [`Planner`], any of them chosen by the algorithm.

use nalgebra::SVector;
use ocp::spec::PlannerAlgorithm;
use ocp::{Problem, Propagator, System};

use crate::config::PlannerConfig;
use crate::error::PlanError;
use crate::observer::Observer;
use crate::paper::PaperPlanner;
use crate::result::PlanResult;
use crate::search::Core;

macro_rules! search_planner {
    ($(#[$doc:meta])* $name:ident, $algorithm:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone)]
        pub struct $name<const NX: usize, const NU: usize, S: System<NX, NU>> {
            core: Core<NX, NU, S>,
        }

        impl<const NX: usize, const NU: usize, S: System<NX, NU>> $name<NX, NU, S> {
            /// Validate `config` (its `algorithm` is ignored) against `problem` and build the
            /// propagator.
            pub fn new(
                problem: &Problem<NX, NU, S>,
                config: &PlannerConfig,
            ) -> Result<Self, PlanError> {
                let config = PlannerConfig {
                    algorithm: $algorithm,
                    ..*config
                };
                Ok(Self {
                    core: Core::new(problem, &config)?,
                })
            }

            /// The problem being solved.
            pub fn problem(&self) -> &Problem<NX, NU, S> {
                &self.core.problem
            }

            /// The configuration.
            pub fn config(&self) -> &PlannerConfig {
                &self.core.config
            }

            /// The propagator the tree is grown with.
            pub fn propagator(&self) -> &Propagator<NX, NU, S> {
                &self.core.propagator
            }

            /// N = T / dt of a fixed horizon.
            pub fn horizon_steps(&self) -> Option<u32> {
                self.core.horizon
            }

            /// Plan from the problem's start `x0`.
            pub fn plan<O: Observer<NX, NU>>(
                &self,
                seed: u64,
                observer: &mut O,
            ) -> PlanResult<NX, NU> {
                self.plan_from(&self.core.problem.x0, seed, observer)
            }

            /// Plan from another start.
            pub fn plan_from<O: Observer<NX, NU>>(
                &self,
                x0: &SVector<f64, NX>,
                seed: u64,
                observer: &mut O,
            ) -> PlanResult<NX, NU> {
                self.core.run(x0, seed, observer)
            }
        }
    };
}

search_planner!(
    /// Hauser & Zhou's AO-RRT: an RRT in state-cost space (x, w_c c) that keeps growing after
    /// the first solution, samples costs below the best and prunes what cannot beat it (see
    /// [`crate::search`] for the loop, [`crate::config::AoRrtParams`] for the parameters).
    ///
    /// The planner's own k-d tree answers as a linear scan would (`config.nearest` is not
    /// used). The tree it returns keeps every node, pruned ones included.
    AoRrtPlanner,
    PlannerAlgorithm::AoRrt
);

search_planner!(
    /// Li, Littlefield & Bekris's Stable Sparse RRT: best-near selection, Monte-Carlo
    /// propagation, witnesses that keep one node each, branch and bound (see
    /// [`crate::search`], [`crate::config::SstParams`]).
    ///
    /// The returned tree holds the nodes that were not removed (renumbered in insertion
    /// order); the indices of [`crate::PlannerEvent::NodeAdded`] refer to the tree during
    /// the run, which also held the removed ones.
    SstPlanner,
    PlannerAlgorithm::Sst
);

/// Any planner, by `config.algorithm`: build once, plan many seeds and starts.
#[derive(Debug, Clone)]
pub enum Planner<const NX: usize, const NU: usize, S: System<NX, NU>> {
    /// `paper`.
    Paper(PaperPlanner<NX, NU, S>),
    /// `ao-rrt`.
    AoRrt(AoRrtPlanner<NX, NU, S>),
    /// `sst`.
    Sst(SstPlanner<NX, NU, S>),
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> Planner<NX, NU, S> {
    /// The planner `config.algorithm` names, validated against `problem`.
    pub fn new(problem: &Problem<NX, NU, S>, config: &PlannerConfig) -> Result<Self, PlanError> {
        Ok(match config.algorithm {
            PlannerAlgorithm::Paper => Self::Paper(PaperPlanner::new(problem, config)?),
            PlannerAlgorithm::AoRrt => Self::AoRrt(AoRrtPlanner::new(problem, config)?),
            PlannerAlgorithm::Sst => Self::Sst(SstPlanner::new(problem, config)?),
        })
    }

    /// The problem being solved.
    pub fn problem(&self) -> &Problem<NX, NU, S> {
        match self {
            Self::Paper(p) => p.problem(),
            Self::AoRrt(p) => p.problem(),
            Self::Sst(p) => p.problem(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        match self {
            Self::Paper(p) => p.config(),
            Self::AoRrt(p) => p.config(),
            Self::Sst(p) => p.config(),
        }
    }

    /// The propagator the tree is grown with.
    pub fn propagator(&self) -> &Propagator<NX, NU, S> {
        match self {
            Self::Paper(p) => p.propagator(),
            Self::AoRrt(p) => p.propagator(),
            Self::Sst(p) => p.propagator(),
        }
    }

    /// N = T / dt of a fixed horizon.
    pub fn horizon_steps(&self) -> Option<u32> {
        match self {
            Self::Paper(p) => p.horizon_steps(),
            Self::AoRrt(p) => p.horizon_steps(),
            Self::Sst(p) => p.horizon_steps(),
        }
    }

    /// Plan from the problem's start `x0`.
    pub fn plan<O: Observer<NX, NU>>(&self, seed: u64, observer: &mut O) -> PlanResult<NX, NU> {
        self.plan_from(&self.problem().x0, seed, observer)
    }

    /// Plan from another start.
    pub fn plan_from<O: Observer<NX, NU>>(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        observer: &mut O,
    ) -> PlanResult<NX, NU> {
        match self {
            Self::Paper(p) => p.plan_from(x0, seed, observer),
            Self::AoRrt(p) => p.plan_from(x0, seed, observer),
            Self::Sst(p) => p.plan_from(x0, seed, observer),
        }
    }
}
