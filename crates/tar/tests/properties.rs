//! Invariants of decoding, planning and re-routing on random networks.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use armsp_environment::map::synthetic::{self, SyntheticConfig};
use armsp_environment::network::{self, Network, NetworkConfig};
use armsp_tar::context::TarContext;
use armsp_tar::decode::{Decoder, Scratch};
use armsp_tar::{Algorithm, Objective, Planner, TarConfig, reroute_network, route};
use proptest::prelude::*;

fn random_network(seed: u64, closed: bool, complete: bool, budget: f64) -> Network {
    let map = synthetic::generate(
        &SyntheticConfig {
            width_cells: 200,
            height_cells: 200,
            land_fraction: 0.15,
            feature_m: 800.0,
            ..Default::default()
        },
        seed % 7,
    )
    .unwrap();
    let cfg = NetworkConfig {
        complete,
        closed_tour: closed,
        budget_s: 4000.0,
        tasks: 10,
        node_tasks: 4,
        waypoints_min: 12,
        waypoints_max: 25,
        min_separation_m: 80.0,
        ..Default::default()
    };
    let mut f = network::generate(&cfg, &map, seed).unwrap().to_file();
    f.budget_s = budget;
    Network::from_file(&f).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn decoded_routes_are_valid_and_budget_aware_ones_within_budget(
        seed in 0u64..10_000, closed in any::<bool>(), complete in any::<bool>(),
        budget in 300.0f64..3000.0, prio in proptest::collection::vec(-200.0f64..100.0, 25)
    ) {
        let net = random_network(seed, closed, complete, budget);
        prop_assume!(net.check_mission().is_ok());
        let n = net.node_count();
        let x = &prio[..n.min(prio.len())];
        prop_assume!(x.len() == n);
        let mut s = Scratch::default();
        let ctx = TarContext::new(&net, Objective::default(), Decoder::BudgetAware, false);
        let d = ctx.decode(x, Decoder::BudgetAware, &mut s);
        prop_assert!(d.complete, "budget-aware decoding always reaches the destination when any route fits");
        let m = route::check(&net, &d.route, true);
        prop_assert!(m.is_ok(), "{:?}", m.err());
        let d = ctx.decode(x, Decoder::Thesis, &mut s);
        if d.complete {
            prop_assert!(route::check(&net, &d.route, false).is_ok());
        }
        // Improvement keeps feasibility.
        let improved = ctx.improve_route(ctx.decode(x, Decoder::BudgetAware, &mut s).route);
        prop_assert!(route::check(&net, &improved, true).is_ok());
    }

}

/// Re-routing never uses an edge already traversed — checked on every random case where a
/// re-routed plan exists; the cases where the route is too short to cut or nothing fits after
/// the cut are counted apart, and most cases must reach the check.
#[test]
fn rerouting_never_uses_a_removed_edge() {
    use proptest::test_runner::{Config, TestRunner};
    let checked = std::cell::Cell::new(0usize);
    let mut runner = TestRunner::new(Config::with_cases(40));
    runner
        .run(&(0u64..10_000, 1usize..4), |(seed, cut)| {
            let net = random_network(seed, false, false, 2500.0);
            prop_assume!(net.check_mission().is_ok());
            let first = Planner::new(
                &net,
                TarConfig {
                    iterations: 10,
                    ..Default::default()
                },
            )
            .unwrap()
            .plan(Algorithm::Ga, seed)
            .unwrap();
            prop_assume!(first.route.len() > cut);
            let at = first.route[cut];
            let traversed: Vec<usize> = first.metrics.edges[..cut].to_vec();
            let spent: f64 = route::metrics(&net, &first.route[..=cut]).unwrap().time_s;
            let sub = reroute_network(
                &net,
                at,
                net.budget_s - spent,
                &traversed,
                &first.route[..cut],
            );
            if sub.check_mission().is_err() {
                return Ok(()); // nothing fits: the Synchron reports it
            }
            checked.set(checked.get() + 1);
            for alg in [Algorithm::Aco, Algorithm::Pso, Algorithm::De] {
                let r = Planner::new(
                    &sub,
                    TarConfig {
                        iterations: 10,
                        ..Default::default()
                    },
                )
                .unwrap()
                .plan(alg, seed)
                .unwrap();
                prop_assert_eq!(r.route[0], at);
                let m = route::check(&sub, &r.route, true).unwrap();
                for k in &m.edges {
                    prop_assert!(
                        !traversed.contains(k),
                        "{} used removed edge {}",
                        alg.name(),
                        k
                    );
                }
            }
            Ok(())
        })
        .unwrap();
    assert!(
        checked.get() >= 25,
        "only {} of 40 cases re-routed",
        checked.get()
    );
}

#[test]
fn results_are_reproducible_and_thread_independent() {
    let net = random_network(3, false, false, 2500.0);
    let cfg = TarConfig {
        iterations: 20,
        parallel: true,
        ..Default::default()
    };
    let planner = Planner::new(&net, cfg).unwrap();
    for alg in Algorithm::METAHEURISTICS.into_iter().chain([Algorithm::De]) {
        let run = |t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| planner.plan(alg, 9).unwrap())
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a.route, b.route, "{}", alg.name());
        assert_eq!(a.history, b.history, "{}", alg.name());
    }
}
