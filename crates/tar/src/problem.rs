//! The TAR as `metaheur` problems: priority vectors for the continuous solvers (GA, BBO, PSO
//! and any user solver) and a construction for the ACO.

use metaheur::aco::{Candidate, Construction, Finished};
use metaheur::{Bounds, MetaheurError, Problem};

use crate::context::{Evaluated, TarContext};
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

impl Construction for AntProblem<'_, '_> {
    type State = AntState;
    type Solution = Evaluated;

    fn components(&self) -> usize {
        self.ctx.node_count()
    }

    fn start(&self) -> (AntState, usize) {
        let s = self.ctx.start;
        (
            AntState {
                route: vec![s],
                time: self.ctx.node_time[s],
                done: false,
            },
            s,
        )
    }

    /// Eligible next waypoints with η = (weight collected + floor) / time taken.
    fn candidates(&self, st: &AntState, out: &mut Vec<Candidate>) {
        if st.done {
            return;
        }
        let ctx = self.ctx;
        let moves = crate::decode::with_scratch(|s| ctx.eligible_moves(&st.route, st.time, s));
        for (w, k, t_new) in moves {
            let gain = ctx.edge_weight[k]
                + if w == ctx.start && ctx.closed {
                    0.0
                } else {
                    ctx.node_weight[w]
                };
            let dt = (t_new - st.time).max(1e-9);
            out.push(Candidate {
                component: w,
                heuristic: (gain.max(0.0) + self.eta_floor) / dt,
            });
        }
    }

    fn extend(&self, st: &mut AntState, c: usize) {
        let ctx = self.ctx;
        let cur = *st.route.last().unwrap_or(&ctx.start);
        if let Some(k) = ctx.edge(cur, c) {
            st.time += ctx.edge_time[k];
        }
        st.route.push(c);
        if c == ctx.destination {
            st.done = true;
        } else {
            st.time += ctx.node_time[c];
        }
    }

    fn is_complete(&self, st: &AntState) -> bool {
        st.done
    }

    fn finish(&self, st: AntState, _trail: &[usize]) -> Finished<Evaluated> {
        let complete = st.done || (self.ctx.closed && st.route.len() == 1);
        let e = self.ctx.evaluate_route(Decoded {
            route: st.route,
            complete,
        });
        let trail = Some(e.route.clone());
        Finished {
            cost: e.cost,
            solution: e,
            trail,
        }
    }
}

impl TarContext<'_> {
    /// Moves allowed from the end of `route` (elapsed `time`) under the decoder's mask:
    /// `(next waypoint, edge, time after the move)`.
    pub(crate) fn eligible_moves(
        &self,
        route: &[usize],
        time: f64,
        s: &mut Scratch,
    ) -> Vec<(usize, usize, f64)> {
        s.sync_visited(self.n, route, self.closed);
        let cur = *route.last().unwrap_or(&self.start);
        let budget = self.budget * (1.0 + 1e-12);
        let mut out = Vec::new();
        for &(w, k) in &self.adjacency[cur] {
            let closing = self.closed && w == self.start;
            if closing && route.len() < 3 {
                continue;
            }
            if !closing && s.is_visited(w) {
                continue;
            }
            let t_new = time + self.edge_time[k] + if closing { 0.0 } else { self.node_time[w] };
            if self.decoder == Decoder::BudgetAware {
                let ok = if closing || w == self.destination {
                    t_new <= budget
                } else {
                    let blocked = if self.closed && cur == self.start {
                        Some(k)
                    } else {
                        None
                    };
                    t_new + self.dist_static[w] <= budget
                        && t_new + self.remaining_public(w, blocked, s) <= budget
                };
                if !ok {
                    continue;
                }
            }
            out.push((w, k, t_new));
        }
        out
    }
}
