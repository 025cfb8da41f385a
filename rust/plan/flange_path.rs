//! Stage 2 of "apf": the flange path, by improved A* among the obstacles inflated by the
//! flange capsule radius plus the clearance (§2).

use std::time::Instant;

use super::context::{secs_since, Ctx, Staged, Stop};
use super::status::PlanStatus;
use crate::error::CoreResult;
use crate::geometry::{ConvexPolyhedron, Scene};
use crate::math::Point3;
use crate::search::{key_node_astar, SearchResult, SearchSettings, SearchStatus};

/// Extra margin (m) the flange path keeps beyond flange radius + clearance when it can.
pub const SEARCH_MARGIN_M: f64 = 0.003;

/// The flange path from `p_start` to `p_goal`; `None` when there is none but the fallback
/// may still connect the joint states (it is on).
pub(crate) fn flange_path(
    ctx: &mut Ctx<'_>,
    p_start: &Point3,
    p_goal: &Point3,
) -> Staged<Option<Vec<Point3>>> {
    let t = Instant::now();
    let searched = search_with_margin(ctx, p_start, p_goal);
    ctx.report.times.search += secs_since(t);
    let search = searched?;
    ctx.report.nodes_expanded = search.nodes_expanded;
    ctx.report.nodes_generated = search.nodes_generated;
    let fallback = ctx.settings.fallback.enabled;
    match search.status {
        SearchStatus::Success => {
            ctx.report.searched_tool_path.clone_from(&search.points);
            Ok(Some(search.points))
        }
        _ if fallback => Ok(None),
        SearchStatus::NodeLimit | SearchStatus::TimeLimit => {
            let status = if search.status == SearchStatus::NodeLimit {
                PlanStatus::NodeLimit
            } else {
                PlanStatus::TimeLimit
            };
            Err(Stop::new(
                status,
                format!("flange-path search stopped: {}", search.status.name()),
            ))
        }
        _ => Err(Stop::new(
            PlanStatus::NoPath,
            format!(
                "no flange path ({}) and the fallback is off",
                search.status.name()
            ),
        )),
    }
}

/// First with a small extra margin, so the flange is not at exactly zero slack along the
/// path (room for the smoothed trajectory); without it when that search fails (a start or
/// goal within the margin).
///
/// The key-node search, not [`crate::search::improved_astar`]'s site graph: these scenes are
/// built per plan and searched once, and a site graph's first query costs more than the
/// key-node search (it finds the links of every site it expands; case 4 of Table III took
/// 5-10 ms against 2 ms).
fn search_with_margin(
    ctx: &Ctx<'_>,
    p_start: &Point3,
    p_goal: &Point3,
) -> CoreResult<SearchResult> {
    let robot = ctx.problem.robot;
    let flange_link = robot.chain.flange_link_index();
    let flange_radius = robot
        .capsules
        .iter()
        .filter(|c| c.link == flange_link)
        .map(|c| c.radius)
        .fold(0.0, f64::max);
    let raw: Vec<ConvexPolyhedron> = ctx
        .problem
        .scene
        .obstacles()
        .iter()
        .map(|o| o.raw.clone())
        .collect();
    let inflation = flange_radius + ctx.clearance_m();
    let settings = SearchSettings {
        step: ctx.settings.search.step_m,
        goal_tolerance: ctx.settings.search.goal_tolerance_m,
    };
    let with_margin = Scene::new(raw.clone(), inflation + SEARCH_MARGIN_M)?;
    let first = key_node_astar(&with_margin, p_start, p_goal, &settings, ctx.budget)?;
    if first.status == SearchStatus::Success {
        return Ok(first);
    }
    key_node_astar(
        &Scene::new(raw, inflation)?,
        p_start,
        p_goal,
        &settings,
        ctx.budget,
    )
}
