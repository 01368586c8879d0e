//! [`ShippedPlanner`]: any of the shipped planners, chosen by its algorithm.

use nalgebra::SVector;
use ocp::{Problem, Propagator, System};

use crate::ao_rrt::AoRrtPlanner;
use crate::error::PlanError;
use crate::executor::Termination;
use crate::kfmt_star::KfmtStarPlanner;
use crate::krrt_star::KrrtStarPlanner;
use crate::observer::Observer;
use crate::paper::PaperPlanner;
use crate::planner::DynPlanner;
use crate::result::PlanResult;
use crate::settings::{PlannerAlgorithm, PlannerSettings};
use crate::sst::SstPlanner;

/// A shipped planner by its algorithm: build once, plan many seeds and starts.
#[derive(Debug, Clone)]
pub enum ShippedPlanner<const NX: usize, const NU: usize, S: System<NX, NU>> {
    /// `paper`.
    Paper(PaperPlanner<NX, NU, S>),
    /// `ao-rrt`.
    AoRrt(AoRrtPlanner<NX, NU, S>),
    /// `sst`.
    Sst(SstPlanner<NX, NU, S>),
    /// `krrt-star`.
    KrrtStar(KrrtStarPlanner<NX, NU, S>),
    /// `kfmt-star`.
    KfmtStar(KfmtStarPlanner<NX, NU, S>),
}

macro_rules! each {
    ($self:expr, $p:ident => $body:expr) => {
        match $self {
            Self::Paper($p) => $body,
            Self::AoRrt($p) => $body,
            Self::Sst($p) => $body,
            Self::KrrtStar($p) => $body,
            Self::KfmtStar($p) => $body,
        }
    };
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> ShippedPlanner<NX, NU, S> {
    /// The planner `algorithm` with `settings`, validated against `problem`.
    pub fn new(
        algorithm: PlannerAlgorithm,
        problem: &Problem<NX, NU, S>,
        settings: &PlannerSettings,
    ) -> Result<Self, PlanError> {
        Ok(match algorithm {
            PlannerAlgorithm::Paper => Self::Paper(PaperPlanner::new(problem, settings)?),
            PlannerAlgorithm::AoRrt => Self::AoRrt(AoRrtPlanner::new(problem, settings)?),
            PlannerAlgorithm::Sst => Self::Sst(SstPlanner::new(problem, settings)?),
            PlannerAlgorithm::KrrtStar => Self::KrrtStar(KrrtStarPlanner::new(problem, settings)?),
            PlannerAlgorithm::KfmtStar => Self::KfmtStar(KfmtStarPlanner::new(problem, settings)?),
        })
    }

    /// The algorithm.
    pub fn algorithm(&self) -> PlannerAlgorithm {
        match self {
            Self::Paper(_) => PlannerAlgorithm::Paper,
            Self::AoRrt(_) => PlannerAlgorithm::AoRrt,
            Self::Sst(_) => PlannerAlgorithm::Sst,
            Self::KrrtStar(_) => PlannerAlgorithm::KrrtStar,
            Self::KfmtStar(_) => PlannerAlgorithm::KfmtStar,
        }
    }

    /// The problem being solved.
    pub fn problem(&self) -> &Problem<NX, NU, S> {
        each!(self, p => p.problem())
    }

    /// The settings.
    pub fn settings(&self) -> &PlannerSettings {
        each!(self, p => p.settings())
    }

    /// The propagator the tree is grown with.
    pub fn propagator(&self) -> &Propagator<NX, NU, S> {
        each!(self, p => p.propagator())
    }

    /// N = T / dt of a fixed horizon.
    pub fn horizon_steps(&self) -> Option<u32> {
        each!(self, p => p.horizon_steps())
    }

    /// Plan from the problem's start `x0`.
    pub fn plan<O: Observer<NX, NU> + ?Sized>(
        &self,
        seed: u64,
        termination: &Termination,
        observer: &mut O,
    ) -> PlanResult<NX, NU> {
        self.plan_from(&self.problem().x0, seed, termination, observer)
    }

    /// Plan from another start.
    pub fn plan_from<O: Observer<NX, NU> + ?Sized>(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        termination: &Termination,
        observer: &mut O,
    ) -> PlanResult<NX, NU> {
        each!(self, p => p.plan_from(x0, seed, termination, observer))
    }
}

impl<const NX: usize, const NU: usize, S: System<NX, NU>> DynPlanner<NX, NU>
    for ShippedPlanner<NX, NU, S>
{
    fn plan_dyn(
        &self,
        x0: &SVector<f64, NX>,
        seed: u64,
        termination: &Termination,
        observer: &mut dyn Observer<NX, NU>,
    ) -> PlanResult<NX, NU> {
        self.plan_from(x0, seed, termination, observer)
    }

    fn horizon_steps(&self) -> Option<u32> {
        ShippedPlanner::horizon_steps(self)
    }
}
