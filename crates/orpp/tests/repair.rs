//! Repair before re-planning (`orpp.repair_first`, docs/MODEL.md "Execution and
//! re-planning"): a path the new information made infeasible is first repaired by the warm
//! re-plan's local search, and the full re-plan runs only when the repair finds nothing
//! feasible.
#![allow(clippy::unwrap_used)]

use armsp_orpp::{ExecutedLeg, OrppAlgorithm, PlanKind};

mod common;

fn fly(seed: u64, alg: OrppAlgorithm, repair_first: bool) -> ExecutedLeg {
    let mut file = common::scenario(4);
    file.orpp.repair_first = repair_first;
    common::fly(&file, seed, alg)
}

fn count(leg: &ExecutedLeg, kind: PlanKind) -> usize {
    leg.plans.iter().filter(|p| p.kind == kind).count()
}

#[test]
fn infeasible_paths_are_repaired_locally_before_a_full_plan() {
    // Scenario 4, seed 2, PSO: moving obstacles make the path ahead infeasible several times
    // (measured: 9 full re-plans without repairs).
    let without = fly(2, OrppAlgorithm::Pso, false);
    let with = fly(2, OrppAlgorithm::Pso, true);
    assert_eq!(count(&without, PlanKind::Repair), 0);
    let full_without = count(&without, PlanKind::Full);
    assert!(full_without >= 3, "{full_without} full re-plans");
    let repairs = count(&with, PlanKind::Repair);
    assert!(repairs >= 3, "{repairs} repairs");
    assert!(
        count(&with, PlanKind::Full) < repairs,
        "most infeasible paths are repaired"
    );
    // A repair is a warm re-plan's search: at most its population times its iterations plus
    // the initial population (20 + 20 × 20), far below a full plan's.
    for p in with.plans.iter().filter(|p| p.kind == PlanKind::Repair) {
        assert!(p.evals <= 420, "a repair made {} evaluations", p.evals);
        assert!(p.adopted && p.eval.feasible);
    }
    for p in without.plans.iter().filter(|p| p.kind == PlanKind::Full) {
        assert!(p.evals > 420, "a full re-plan made {} evaluations", p.evals);
    }
    // Both fly the leg; the repairs cost less planning.
    assert!(with.feasible && without.feasible);
    let evals = |l: &ExecutedLeg| l.plans.iter().map(|p| p.evals).sum::<usize>();
    assert!(evals(&with) < evals(&without));
}
