//! The MILP behind [`solve`](super::solve), solved with HiGHS (feature `exact`).

use std::time::Instant;

use armsp_environment::network::Network;
use highs::{HighsModelStatus, RowProblem, Sense};

use super::{ExactConfig, ExactSolution};
use crate::error::TarError;
use crate::maxflow::FlowGraph;

#[derive(Debug, Clone)]
struct Cut {
    side: Vec<usize>,
    k: usize,
    offset: f64,
}

struct Model<'a> {
    net: &'a Network,
    edges: Vec<usize>,
    closed: bool,
    cuts: Vec<Cut>,
}

enum Goal {
    MaxWeight,
    MinTime { weight_at_least: f64 },
}

impl Model<'_> {
    fn n(&self) -> usize {
        self.net.node_count()
    }

    /// Builds and solves the programme; returns the status and column values.
    fn solve(
        &self,
        integer: bool,
        goal: &Goal,
        seconds: f64,
    ) -> Result<(HighsModelStatus, Vec<f64>, f64), TarError> {
        let net = self.net;
        let n = self.n();
        let (s, d) = (net.start, net.destination);
        let mut pb = RowProblem::default();
        let add = |pb: &mut RowProblem, cost: f64, lo: f64, hi: f64| {
            if integer {
                pb.add_integer_column(cost, lo..=hi)
            } else {
                pb.add_column(cost, lo..=hi)
            }
        };
        let (ew, nw): (Vec<f64>, Vec<f64>) = match goal {
            Goal::MaxWeight => (
                self.edges.iter().map(|&k| net.edge(k).weight).collect(),
                (0..n).map(|v| net.node_weight(v)).collect(),
            ),
            Goal::MinTime { .. } => (
                self.edges.iter().map(|&k| net.edge(k).time_s).collect(),
                (0..n).map(|v| net.node_time(v)).collect(),
            ),
        };
        let x: Vec<_> = ew.iter().map(|&c| add(&mut pb, c, 0.0, 1.0)).collect();
        let y: Vec<_> = (0..n)
            .map(|v| {
                let fixed = v == s || (!self.closed && v == d);
                add(&mut pb, nw[v], if fixed { 1.0 } else { 0.0 }, 1.0)
            })
            .collect();
        let z = self.closed.then(|| add(&mut pb, 0.0, 0.0, 1.0));
        let mut incident: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, &k) in self.edges.iter().enumerate() {
            let e = net.edge(k);
            incident[e.a].push(i);
            incident[e.b].push(i);
        }
        for v in 0..n {
            let deg: Vec<_> = incident[v].iter().map(|&i| (x[i], 1.0)).collect();
            if !self.closed && (v == s || v == d) {
                pb.add_row(1.0..=1.0, deg);
            } else if self.closed && v == s {
                let mut r = deg;
                if let Some(z) = z {
                    r.push((z, -2.0));
                }
                pb.add_row(0.0..=0.0, r);
            } else {
                let mut r = deg;
                r.push((y[v], -2.0));
                pb.add_row(0.0..=0.0, r);
                if let Some(z) = z {
                    pb.add_row(..=0.0, [(y[v], 1.0), (z, -1.0)]);
                }
            }
        }
        let mut time_row: Vec<_> = self
            .edges
            .iter()
            .enumerate()
            .map(|(i, &k)| (x[i], net.edge(k).time_s))
            .collect();
        time_row.extend(
            (0..n)
                .map(|v| (y[v], net.node_time(v)))
                .filter(|(_, t)| *t != 0.0),
        );
        pb.add_row(..=net.budget_s, time_row);
        for (i, &k) in self.edges.iter().enumerate() {
            let e = net.edge(k);
            pb.add_row(..=0.0, [(x[i], 1.0), (y[e.a], -1.0)]);
            pb.add_row(..=0.0, [(x[i], 1.0), (y[e.b], -1.0)]);
        }
        if integer {
            // Single-commodity flow from the start: every visited waypoint consumes one unit,
            // carried only over chosen edges. It rules out every subtour in the integer
            // programme itself (the cuts keep the relaxation strong), so the branch and bound
            // never returns a disconnected solution.
            let cap = n as f64;
            let mut inflow: Vec<Vec<(highs::Col, f64)>> = vec![Vec::new(); n];
            for (i, &k) in self.edges.iter().enumerate() {
                let e = net.edge(k);
                let f_ab = pb.add_column(0.0, 0.0..=cap);
                let f_ba = pb.add_column(0.0, 0.0..=cap);
                pb.add_row(..=0.0, [(f_ab, 1.0), (f_ba, 1.0), (x[i], -cap)]);
                inflow[e.b].push((f_ab, 1.0));
                inflow[e.a].push((f_ab, -1.0));
                inflow[e.a].push((f_ba, 1.0));
                inflow[e.b].push((f_ba, -1.0));
            }
            for v in 0..n {
                if v == s {
                    continue;
                }
                let mut row = std::mem::take(&mut inflow[v]);
                row.push((y[v], -1.0));
                pb.add_row(0.0..=0.0, row);
            }
        }
        if let Goal::MinTime { weight_at_least } = goal {
            let mut w_row: Vec<_> = self
                .edges
                .iter()
                .enumerate()
                .map(|(i, &k)| (x[i], net.edge(k).weight))
                .collect();
            w_row.extend(
                (0..n)
                    .map(|v| (y[v], net.node_weight(v)))
                    .filter(|(_, w)| *w != 0.0),
            );
            pb.add_row(*weight_at_least.., w_row);
        }
        for c in &self.cuts {
            let mut in_q = vec![false; n];
            for &v in &c.side {
                in_q[v] = true;
            }
            let mut row: Vec<_> = self
                .edges
                .iter()
                .enumerate()
                .filter(|(_, k)| {
                    let e = net.edge(**k);
                    in_q[e.a] != in_q[e.b]
                })
                .map(|(i, _)| (x[i], 1.0))
                .collect();
            row.push((y[c.k], -2.0));
            pb.add_row(-c.offset.., row);
        }
        let sense = match goal {
            Goal::MaxWeight => Sense::Maximise,
            Goal::MinTime { .. } => Sense::Minimise,
        };
        let mut model = pb
            .try_optimise(sense)
            .map_err(|e| TarError::Exact(format!("HiGHS rejected the model: {e:?}")))?;
        model.make_quiet();
        model.set_threads(std::num::NonZeroU32::MIN);
        let _ = model.try_set_option("mip_rel_gap", 0.0);
        let _ = model.try_set_option("mip_abs_gap", 1e-7);
        let _ = model.try_set_option("time_limit", seconds.max(0.01));
        let solved = model
            .try_solve()
            .map_err(|e| TarError::Exact(format!("HiGHS failed: {e:?}")))?;
        let status = solved.status();
        let obj = solved.objective_value();
        Ok((status, solved.get_solution().columns().to_vec(), obj))
    }

    /// Violated cuts of a solution (edge values first, then node values).
    fn separate(&self, cols: &[f64]) -> Vec<Cut> {
        let net = self.net;
        let n = self.n();
        let (s, d) = (net.start, net.destination);
        let m = self.edges.len();
        let yv = |v: usize| cols[m + v];
        let mut order: Vec<usize> = (0..n).filter(|&v| v != s && yv(v) > 1e-6).collect();
        order.sort_by(|a, b| yv(*b).total_cmp(&yv(*a)).then(a.cmp(b)));
        let mut covered = vec![false; n];
        let mut cuts = Vec::new();
        for k in order {
            if covered[k] {
                continue;
            }
            let mut g = FlowGraph::new(n);
            for (i, &e) in self.edges.iter().enumerate() {
                if cols[i] > 1e-9 {
                    let e = net.edge(e);
                    g.add_undirected(e.a, e.b, cols[i]);
                }
            }
            if !self.closed {
                g.add_undirected(s, d, 1.0);
            }
            let (flow, sink_side) = g.min_cut(s, k);
            if flow < 2.0 * yv(k) - 1e-6 {
                let side: Vec<usize> = (0..n).filter(|&v| sink_side[v]).collect();
                let offset = if !self.closed && sink_side[d] {
                    1.0
                } else {
                    0.0
                };
                for &v in &side {
                    covered[v] = true;
                }
                cuts.push(Cut { side, k, offset });
            }
        }
        cuts
    }

    fn route_of(&self, cols: &[f64]) -> Result<Vec<usize>, TarError> {
        let net = self.net;
        let n = self.n();
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, &k) in self.edges.iter().enumerate() {
            if cols[i] > 0.5 {
                let e = net.edge(k);
                adj[e.a].push(e.b);
                adj[e.b].push(e.a);
            }
        }
        let (s, d) = (net.start, net.destination);
        let mut route = vec![s];
        let mut prev = usize::MAX;
        let mut cur = s;
        loop {
            if (cur == d && route.len() > 1) || (self.closed && adj[s].is_empty()) {
                break;
            }
            let next = adj[cur]
                .iter()
                .copied()
                .find(|&w| w != prev || adj[cur].len() == 1);
            let Some(next) = next else {
                return Err(TarError::Exact(
                    "integer solution is not a connected route".into(),
                ));
            };
            route.push(next);
            prev = cur;
            cur = next;
            if route.len() > n + 1 {
                return Err(TarError::Exact("integer solution does not close".into()));
            }
        }
        Ok(route)
    }
}

/// Proves the max-weight optimum of `net` (removed edges excluded).
pub fn solve(net: &Network, cfg: &ExactConfig) -> Result<ExactSolution, TarError> {
    net.check_mission()?;
    let started = Instant::now();
    let left = || cfg.time_limit_s - started.elapsed().as_secs_f64();
    // An edge can only be used if some route through it fits the budget: the shortest time
    // from the start to one end (tasks done), the edge, the other end's task, the shortest
    // time from there to the destination. Dropping the others shrinks the programme a lot.
    let closed = net.is_closed_tour();
    let to_dest = net.shortest_times_to(net.destination, |_| false);
    let from_start = net.shortest_times_to(net.start, |_| false);
    let budget = net.budget_s * (1.0 + 1e-9);
    let via = |p: usize, q: usize, t: f64| {
        if !closed && p == net.destination {
            return f64::INFINITY; // a path never leaves its destination
        }
        let at_q = if closed && q == net.start {
            0.0
        } else {
            net.node_time(q) + to_dest[q]
        };
        from_start[p] + net.node_time(p) + t + at_q
    };
    let edges: Vec<usize> = net
        .active_edges()
        .filter(|(_, e)| via(e.a, e.b, e.time_s).min(via(e.b, e.a, e.time_s)) <= budget)
        .map(|(k, _)| k)
        .collect();
    let mut model = Model {
        net,
        edges,
        closed: net.is_closed_tour(),
        cuts: Vec::new(),
    };
    let timeout = || {
        TarError::Exact(format!(
            "no proof of optimality within {} s (tar.exact.time_limit_s)",
            cfg.time_limit_s
        ))
    };
    // Cutting planes on the LP relaxation.
    let mut lp_bound = f64::INFINITY;
    for _ in 0..cfg.lp_cut_rounds {
        if left() <= 0.0 {
            return Err(timeout());
        }
        let (status, cols, obj) = model.solve(false, &Goal::MaxWeight, left())?;
        if status != HighsModelStatus::Optimal {
            return Err(TarError::Exact(format!(
                "LP relaxation ended with {status:?}"
            )));
        }
        lp_bound = obj;
        let cuts = model.separate(&cols);
        if cuts.is_empty() {
            break;
        }
        model.cuts.extend(cuts);
    }
    // Branch and bound, adding the cuts each integer solution violates.
    let mut mip_solves = 0;
    let (route, weight) = loop {
        if left() <= 0.0 {
            return Err(timeout());
        }
        let (status, cols, obj) = model.solve(true, &Goal::MaxWeight, left())?;
        mip_solves += 1;
        match status {
            HighsModelStatus::Optimal => {}
            HighsModelStatus::ReachedTimeLimit => return Err(timeout()),
            other => {
                return Err(TarError::Exact(format!(
                    "integer programme ended with {other:?}"
                )));
            }
        }
        let cuts = model.separate(&cols);
        if cuts.is_empty() {
            break (model.route_of(&cols)?, obj);
        }
        model.cuts.extend(cuts);
    };
    let mut best = route;
    let mut least_time_proven = false;
    if cfg.least_time {
        let goal = Goal::MinTime {
            weight_at_least: weight - 1e-6 * weight.abs().max(1.0),
        };
        loop {
            if left() <= 0.0 {
                break;
            }
            let Ok((status, cols, _)) = model.solve(true, &goal, left()) else {
                break;
            };
            mip_solves += 1;
            if status != HighsModelStatus::Optimal {
                break;
            }
            let cuts = model.separate(&cols);
            if cuts.is_empty() {
                if let Ok(r) = model.route_of(&cols) {
                    best = r;
                    least_time_proven = true;
                }
                break;
            }
            model.cuts.extend(cuts);
        }
    }
    Ok(ExactSolution {
        route: best,
        weight,
        lp_bound,
        mip_solves,
        cuts: model.cuts.len(),
        least_time_proven,
    })
}
