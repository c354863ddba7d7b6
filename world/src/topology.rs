//! The topological map: a petgraph graph of waypoints (location centres, doors, hallway
//! junctions, and points on each hallway's centre line) whose edges are straight stretches of
//! floor the robot can drive, weighted by their length.
//!
//! Every edge joins two waypoints of one location, and locations are rectangles, so an edge
//! never crosses a wall. Rooms are stars: each door is joined to the room's centre. Hallways
//! are lanes: each door or junction is joined to the nearest point of the hallway's centre
//! line, and the points on the centre line are joined in order, so the robot drives down the
//! middle of a hallway as a person would.

pub use petgraph::graph::NodeIndex;
use petgraph::graph::UnGraph;
use petgraph::visit::EdgeRef;

use crate::geometry::{EPSILON, Point, show_point};
use crate::map::{Door, DoorId, Junction, Location, LocationId, LocationKind, Map};

/// What a waypoint stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaypointKind {
    /// The centre of a room or hallway: where `drive-to-location` ends.
    Centre(LocationId),
    /// The middle of a door.
    Door(DoorId),
    /// The middle of the open edge between two hallways.
    Junction(LocationId, LocationId),
    /// A point on a hallway's centre line, level with a door or junction.
    Lane(LocationId),
}

/// A node of the topological map.
#[derive(Debug, Clone)]
pub struct Waypoint {
    pub position: Point,
    pub kind: WaypointKind,
    /// The locations whose floor the waypoint is on (two for doors and junctions).
    pub locations: Vec<LocationId>,
}

/// A way to drive: the waypoints in order and the length of the whole way.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// The waypoints after the start, the last being the destination's centre.
    pub waypoints: Vec<NodeIndex>,
    /// Their positions.
    pub points: Vec<Point>,
    /// Metres, from the start to the destination's centre.
    pub length: f64,
}

/// The waypoint graph of a building.
#[derive(Debug, Clone)]
pub struct Topology {
    graph: UnGraph<Waypoint, f64>,
    centres: Vec<NodeIndex>,
}

impl Topology {
    pub(crate) fn build(
        locations: &[Location],
        doors: &[Door],
        junctions: &[Junction],
    ) -> Topology {
        let mut topology = Topology { graph: UnGraph::default(), centres: Vec::new() };
        for location in locations {
            let centre = topology.add_waypoint(
                location.centre(),
                WaypointKind::Centre(location.id),
                &[location.id],
            );
            topology.centres.push(centre);
        }
        let mut boundary: Vec<Vec<NodeIndex>> = vec![Vec::new(); locations.len()];
        for door in doors {
            let node =
                topology.add_waypoint(door.position, WaypointKind::Door(door.id), &door.between);
            for location in door.between {
                boundary[location.0].push(node);
            }
        }
        for junction in junctions {
            let [a, b] = junction.between;
            let node = topology.add_waypoint(
                junction.opening.midpoint(),
                WaypointKind::Junction(a, b),
                &junction.between,
            );
            boundary[a.0].push(node);
            boundary[b.0].push(node);
        }
        for location in locations {
            let centre = topology.centres[location.id.0];
            let entries = &boundary[location.id.0];
            match location.kind {
                LocationKind::Room => {
                    for &entry in entries {
                        topology.connect(centre, entry);
                    }
                }
                LocationKind::Hallway => topology.build_lane(location, centre, entries),
            }
        }
        topology
    }

    /// Joins each entry of a hallway to its centre line, and the centre line's points in
    /// order along it.
    fn build_lane(&mut self, hallway: &Location, centre: NodeIndex, entries: &[NodeIndex]) {
        let rect = hallway.rect;
        let along_x = rect.width() >= rect.depth();
        let middle = rect.centre();
        let mut lane = vec![centre];
        for &entry in entries {
            let position = self.graph[entry].position;
            let projected = if along_x {
                Point::new(position.x.clamp(rect.min.x, rect.max.x), middle.y)
            } else {
                Point::new(middle.x, position.y.clamp(rect.min.y, rect.max.y))
            };
            if (projected - position).norm() < EPSILON {
                lane.push(entry);
            } else {
                let point =
                    self.add_waypoint(projected, WaypointKind::Lane(hallway.id), &[hallway.id]);
                self.connect(entry, point);
                lane.push(point);
            }
        }
        let coordinate = |topology: &Topology, node: NodeIndex| {
            let position = topology.graph[node].position;
            if along_x { position.x } else { position.y }
        };
        lane.sort_by(|&a, &b| coordinate(self, a).total_cmp(&coordinate(self, b)));
        lane.dedup();
        for pair in lane.windows(2) {
            self.connect(pair[0], pair[1]);
        }
    }

    /// Adds a waypoint, or returns the one already at this position (adding the locations).
    fn add_waypoint(
        &mut self,
        position: Point,
        kind: WaypointKind,
        locations: &[LocationId],
    ) -> NodeIndex {
        let existing = self
            .graph
            .node_indices()
            .find(|&node| (self.graph[node].position - position).norm() < EPSILON);
        match existing {
            Some(node) => {
                for &location in locations {
                    if !self.graph[node].locations.contains(&location) {
                        self.graph[node].locations.push(location);
                    }
                }
                node
            }
            None => self.graph.add_node(Waypoint { position, kind, locations: locations.to_vec() }),
        }
    }

    fn connect(&mut self, a: NodeIndex, b: NodeIndex) {
        if a != b {
            let length = (self.graph[a].position - self.graph[b].position).norm();
            self.graph.update_edge(a, b, length);
        }
    }

    pub fn graph(&self) -> &UnGraph<Waypoint, f64> {
        &self.graph
    }

    pub fn waypoint(&self, node: NodeIndex) -> &Waypoint {
        &self.graph[node]
    }

    /// The waypoint at the centre of a location.
    pub fn centre(&self, location: LocationId) -> NodeIndex {
        self.centres[location.0]
    }

    /// The shortest way from one location's centre to another's.
    pub fn shortest_path(&self, from: LocationId, to: LocationId) -> Option<Route> {
        let start = self.centre(from);
        let (length, nodes) = self.search(start, self.centre(to))?;
        let waypoints: Vec<NodeIndex> = nodes.into_iter().skip(1).collect();
        let points = waypoints.iter().map(|&node| self.graph[node].position).collect();
        Some(Route { waypoints, points, length })
    }

    /// The shortest way from a point in `start_location` to the centre of `to`: straight to
    /// one of the start location's waypoints (a straight line within one rectangle crosses
    /// no wall), then along the graph.
    pub fn route_from(
        &self,
        start: Point,
        start_location: LocationId,
        to: LocationId,
    ) -> Option<Route> {
        self.route_to_waypoint(start, start_location, self.centre(to))
    }

    /// The shortest way from a point in `start_location` to the waypoint `goal`, as
    /// [`Topology::route_from`] drives it.
    pub fn route_to_waypoint(
        &self,
        start: Point,
        start_location: LocationId,
        goal: NodeIndex,
    ) -> Option<Route> {
        if goal.index() >= self.graph.node_count() {
            return None;
        }
        let distances = petgraph::algo::dijkstra(&self.graph, goal, None, |edge| *edge.weight());
        let mut best: Option<(f64, NodeIndex)> = None;
        for node in self.graph.node_indices() {
            let waypoint = &self.graph[node];
            if !waypoint.locations.contains(&start_location) {
                continue;
            }
            let Some(&rest) = distances.get(&node) else {
                continue;
            };
            let total = (waypoint.position - start).norm() + rest;
            if best.is_none_or(|(best_total, _)| total < best_total - EPSILON) {
                best = Some((total, node));
            }
        }
        let (length, first) = best?;
        let (_, nodes) = self.search(first, goal)?;
        let waypoints: Vec<NodeIndex> = nodes
            .into_iter()
            .skip_while(|&node| (self.graph[node].position - start).norm() < EPSILON)
            .collect();
        let points = waypoints.iter().map(|&node| self.graph[node].position).collect();
        Some(Route { waypoints, points, length })
    }

    fn search(&self, start: NodeIndex, goal: NodeIndex) -> Option<(f64, Vec<NodeIndex>)> {
        let goal_position = self.graph[goal].position;
        petgraph::algo::astar(
            &self.graph,
            start,
            |node| node == goal,
            |edge| *edge.weight(),
            |node| (self.graph[node].position - goal_position).norm(),
        )
    }

    /// Whether the robot can drive from one location to the other.
    pub fn connects(&self, from: LocationId, to: LocationId) -> bool {
        petgraph::algo::has_path_connecting(&self.graph, self.centre(from), self.centre(to), None)
    }

    /// The edges as pairs of waypoints with their lengths, in the graph's order.
    pub fn edges(&self) -> impl Iterator<Item = (NodeIndex, NodeIndex, f64)> + '_ {
        self.graph.edge_references().map(|edge| (edge.source(), edge.target(), *edge.weight()))
    }

    /// A name for a waypoint: `R5`, `door R5/west`, `junction west/south`, `west (11, 5)`.
    pub fn waypoint_name(&self, node: NodeIndex, map: &Map) -> String {
        let waypoint = &self.graph[node];
        match waypoint.kind {
            WaypointKind::Centre(location) => map.location(location).key.clone(),
            WaypointKind::Door(door) => format!("door {}", map.door_name(door)),
            WaypointKind::Junction(a, b) => {
                format!("junction {}/{}", map.location(a).key, map.location(b).key)
            }
            WaypointKind::Lane(hallway) => {
                format!("{} {}", map.location(hallway).key, show_point(waypoint.position))
            }
        }
    }
}
