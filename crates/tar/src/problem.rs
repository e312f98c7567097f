//! The TAR as `metaheur` problems: priority vectors for the continuous solvers (GA, BBO, PSO
//! and any user solver) and a construction for the ACO.

use armsp_metaheur::aco::{Ant, Candidate, Construction};
use armsp_metaheur::{Bounds, MetaheurError, Problem};

use crate::context::TarContext;
use crate::decode::{Decoded, Decoder, Scratch};

/// Lower bound of a priority (thesis §3.2.1: priorities in [−200, 100]).
pub const PRIORITY_MIN: f64 = -200.0;
/// Upper bound of a priority.
pub const PRIORITY_MAX: f64 = 100.0;

/// Priority vectors (one value per waypoint in [−200, 100]) decoded into routes.
pub struct PriorityProblem<'c, 'n> {
    ctx: &'c TarContext<'n>,
    bounds: Bounds,
}

impl<'c, 'n> PriorityProblem<'c, 'n> {
    /// The problem over `ctx`'s network.
    pub fn new(ctx: &'c TarContext<'n>) -> Result<Self, MetaheurError> {
        Ok(PriorityProblem {
            ctx,
            bounds: Bounds::uniform(ctx.node_count(), PRIORITY_MIN, PRIORITY_MAX)?,
        })
    }
}

impl Problem for PriorityProblem<'_, '_> {
    fn bounds(&self) -> &Bounds {
        &self.bounds
    }
    fn cost(&self, x: &[f64]) -> f64 {
        self.ctx.evaluate_priorities(x).cost
    }

    /// Lamarckian improvement: when the improvement step changed the decoded route, `x` is
    /// rewritten to priorities that decode to the improved route (its order below kept), so
    /// the population inherits what the local search found.
    fn cost_mut(&self, x: &mut [f64]) -> f64 {
        let e = self.ctx.evaluate_priorities(x);
        if e.improved {
            let enc = self.ctx.encode(&e.route, x);
            x.copy_from_slice(&enc);
        }
        e.cost
    }
}

/// A partial route of an ant.
#[derive(Debug, Clone)]
pub struct AntState {
    route: Vec<usize>,
    /// `visited[v]`: `v` is on `route` (kept as the route grows, so that a step's mask does
    /// not rebuild it).
    visited: Vec<bool>,
    time: f64,
    done: bool,
}

/// Routes built edge by edge by ants, with the decoder's feasibility mask (thesis §3.4.1).
pub struct AntProblem<'c, 'n> {
    ctx: &'c TarContext<'n>,
    /// Heuristic floor so that untasked edges keep a chance.
    eta_floor: f64,
}

impl<'c, 'n> AntProblem<'c, 'n> {
    /// The construction over `ctx`'s network.
    pub fn new(ctx: &'c TarContext<'n>) -> Self {
        let total = ctx.scale.total;
        let n_items = (ctx.net.active_edges().count() + ctx.node_count()).max(1) as f64;
        AntProblem {
            ctx,
            eta_floor: 0.05 * total / n_items,
        }
    }
}

impl AntProblem<'_, '_> {
    /// The heuristic desirability of the move to `w` over edge `k` (thesis §3.4.1):
    /// η = (weight the move collects + floor) / time it takes, the move's own task and the
    /// task at `w` (none when it closes a tour at the start). It depends on the pair alone.
    fn eta(&self, w: usize, k: usize) -> f64 {
        let ctx = self.ctx;
        let closing = ctx.closed && w == ctx.start;
        let (node_w, node_t) = if closing {
            (0.0, 0.0)
        } else {
            (ctx.node_weight[w], ctx.node_time[w])
        };
        let gain = ctx.edge_weight[k] + node_w;
        let dt = (ctx.edge_time[k] + node_t).max(1e-9);
        (gain.max(0.0) + self.eta_floor) / dt
    }
}

impl Construction for AntProblem<'_, '_> {
    type State = AntState;
    type Solution = Decoded;

    fn components(&self) -> usize {
        self.ctx.node_count()
    }

    fn start(&self) -> (AntState, usize) {
        let (s, n) = (self.ctx.start, self.ctx.node_count());
        let mut route = Vec::with_capacity(n + 1);
        route.push(s);
        let mut visited = vec![false; n];
        visited[s] = true;
        (
            AntState {
                route,
                visited,
                time: self.ctx.node_time[s],
                done: false,
            },
            s,
        )
    }

    /// Next waypoints that pass the cheap part of the decoder's mask (unvisited, and for the
    /// budget-aware mask within budget by the static shortest completion), with the move's η
    /// (weight it collects + floor, over its time: the pair's alone);
    /// [`accept`](Construction::accept) makes the exact reachability check for the one an ant
    /// picks.
    fn candidates(&self, st: &AntState, out: &mut Vec<Candidate>) {
        if st.done {
            return;
        }
        self.ctx
            .cheap_moves(&st.route, st.time, &st.visited, |w, k, _| {
                out.push(Candidate {
                    component: w,
                    heuristic: self.eta(w, k),
                });
            });
    }

    /// Every edge's η both ways: the colony raises them to β once per colony.
    fn pair_heuristics(&self) -> Option<Vec<(usize, usize, f64)>> {
        let ctx = self.ctx;
        let mut out = Vec::new();
        for a in 0..ctx.node_count() {
            for &(w, k) in &ctx.adjacency[a] {
                out.push((a, w, self.eta(w, k)));
            }
        }
        Some(out)
    }

    fn accept(&self, st: &AntState, w: usize) -> bool {
        let ctx = self.ctx;
        crate::decode::with_scratch(|s| ctx.move_feasible(st, w, s))
    }

    fn extend(&self, st: &mut AntState, c: usize) {
        let ctx = self.ctx;
        let cur = *st.route.last().unwrap_or(&ctx.start);
        if let Some(k) = ctx.edge(cur, c) {
            st.time += ctx.edge_time[k];
        }
        st.route.push(c);
        st.visited[c] = true;
        if c == ctx.destination {
            st.done = true;
        } else {
            st.time += ctx.node_time[c];
        }
    }

    fn is_complete(&self, st: &AntState) -> bool {
        st.done
    }

    fn finish(&self, st: AntState) -> Decoded {
        let complete = st.done || (self.ctx.closed && st.route.len() == 1);
        Decoded {
            route: st.route,
            complete,
        }
    }

    /// The route's cost after the improvement step ([`TarContext::evaluate_route`]); the ant
    /// then holds the improved route, and its trail — what the pheromone reinforces — is it.
    fn evaluate(&self, ant: &mut Ant<Decoded>) -> f64 {
        let e = self.ctx.evaluate_route_ref(&ant.solution);
        ant.solution.route.clone_from(&e.route);
        ant.trail = e.route;
        e.cost
    }
}

impl TarContext<'_> {
    /// Calls `f(next, edge, time after the move)` for every move from the end of `route`
    /// (elapsed `time`, its waypoints marked in `visited`) that passes the cheap tests of the
    /// decoder's mask.
    pub(crate) fn cheap_moves(
        &self,
        route: &[usize],
        time: f64,
        visited: &[bool],
        mut f: impl FnMut(usize, usize, f64),
    ) {
        let cur = *route.last().unwrap_or(&self.start);
        let budget = self.budget * (1.0 + 1e-12);
        for &(w, k) in &self.adjacency[cur] {
            let closing = self.closed && w == self.start;
            if (closing && route.len() < 3) || (!closing && visited[w]) {
                continue;
            }
            let t_new = time + self.edge_time[k] + if closing { 0.0 } else { self.node_time[w] };
            if self.decoder == Decoder::BudgetAware {
                let lb = if closing || w == self.destination {
                    0.0
                } else {
                    self.dist_static[w]
                };
                if t_new + lb > budget {
                    continue;
                }
            }
            f(w, k, t_new);
        }
    }

    /// The exact part of the mask for the ant's move to `w`: the destination stays reachable
    /// through unvisited waypoints within the budget (always true for the thesis decoder).
    fn move_feasible(&self, st: &AntState, w: usize, s: &mut Scratch) -> bool {
        let (route, time) = (&st.route, st.time);
        if self.decoder == Decoder::Thesis {
            return true;
        }
        let cur = *route.last().unwrap_or(&self.start);
        let closing = self.closed && w == self.start;
        if closing || w == self.destination {
            return true; // the cheap test already checked the budget
        }
        let Some(k) = self.edge(cur, w) else {
            return false;
        };
        let t_new = time + self.edge_time[k] + self.node_time[w];
        let blocked = if self.closed && cur == self.start {
            Some(k)
        } else {
            None
        };
        let budget = self.budget * (1.0 + 1e-12);
        self.reaches_within(w, blocked, (t_new, budget), &st.visited, s)
    }
}
