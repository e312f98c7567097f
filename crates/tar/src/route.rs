//! Routes and their quantities under the network's own numbers (thesis §3.2.1, eq. (3-4)).

use armsp_environment::network::Network;
use serde::Serialize;

use crate::error::TarError;

/// What a route gives: time, weight and tasks, all from the network file's own numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteMetrics {
    /// Route time `T_R`: edge times `t_ij` plus the durations of the node tasks visited, s.
    pub time_s: f64,
    /// Total weight `Σ w`: edge weights (untasked edges included) plus node-task weights.
    pub weight: f64,
    /// Tasks completed (tasked edges traversed and tasked nodes visited).
    pub tasks_completed: usize,
    /// Indices of the edges traversed, in order.
    pub edges: Vec<usize>,
}

/// Metrics of `route` (node indices). Errors when two consecutive nodes have no edge.
pub fn metrics(net: &Network, route: &[usize]) -> Result<RouteMetrics, TarError> {
    let mut time_s = 0.0;
    let mut weight = 0.0;
    let mut tasks = 0;
    let mut edges = Vec::with_capacity(route.len());
    let closed = route.len() > 1 && route.first() == route.last();
    let visited_nodes = if closed {
        &route[..route.len() - 1]
    } else {
        route
    };
    for &v in visited_nodes {
        time_s += net.node_time(v);
        weight += net.node_weight(v);
        tasks += usize::from(net.node(v).task.is_some());
    }
    for w in route.windows(2) {
        let k = net.edge_between(w[0], w[1]).ok_or_else(|| {
            TarError::Route(format!(
                "no edge between waypoints {} and {}",
                net.node(w[0]).id,
                net.node(w[1]).id
            ))
        })?;
        let e = net.edge(k);
        time_s += e.time_s;
        weight += e.weight;
        tasks += usize::from(e.task.is_some());
        edges.push(k);
    }
    Ok(RouteMetrics {
        time_s,
        weight,
        tasks_completed: tasks,
        edges,
    })
}

/// Checks the feasibility rules of thesis §3.2.1: starts at the start and ends at the
/// destination, uses existing (not removed) edges only, no waypoint twice (a closed tour
/// returns to its start once, at the end), no edge twice, and — when `check_budget` — a route
/// time within the budget.
pub fn check(net: &Network, route: &[usize], check_budget: bool) -> Result<RouteMetrics, TarError> {
    let bad = |m: String| Err(TarError::Route(m));
    let (Some(&first), Some(&last)) = (route.first(), route.last()) else {
        return bad("empty route".into());
    };
    if first != net.start {
        return bad(format!(
            "starts at {} instead of the start {}",
            net.node(first).id,
            net.node(net.start).id
        ));
    }
    if last != net.destination {
        return bad(format!(
            "ends at {} instead of the destination {}",
            net.node(last).id,
            net.node(net.destination).id
        ));
    }
    if route.iter().any(|&v| v >= net.node_count()) {
        return bad("node index out of range".into());
    }
    let closed = net.is_closed_tour();
    let body = if closed && route.len() > 1 {
        &route[..route.len() - 1]
    } else {
        route
    };
    let mut seen = vec![false; net.node_count()];
    for &v in body {
        if seen[v] {
            return bad(format!("visits waypoint {} twice", net.node(v).id));
        }
        seen[v] = true;
    }
    if closed && route.len() == 2 {
        return bad("a closed tour needs at least two other waypoints or none".into());
    }
    let m = metrics(net, route)?;
    let mut used = std::collections::HashSet::new();
    for &k in &m.edges {
        if !used.insert(k) {
            let e = net.edge(k);
            return bad(format!(
                "traverses edge {} – {} twice",
                net.node(e.a).id,
                net.node(e.b).id
            ));
        }
    }
    if check_budget && m.time_s > net.budget_s * (1.0 + 1e-9) {
        return bad(format!(
            "route time {:.3} s exceeds the budget {:.3} s",
            m.time_s, net.budget_s
        ));
    }
    Ok(m)
}
