//! Where an object stands on the floor: the rectangle its box covers, which the robot cannot
//! enter and from whose edge a stop's distance is measured (Habitat's ObjectNav measures it to
//! the object's points, not its centre).

use super::Object;

/// A rectangle on the floor: `half` extents along the object's own axes, turned by `yaw`
/// (radians, counter-clockwise from +x) about `centre`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    pub centre: [f64; 2],
    pub half: [f64; 2],
    pub yaw: f64,
}

impl Footprint {
    /// `p` in the rectangle's own axes.
    fn local(&self, p: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (p[0] - self.centre[0], p[1] - self.centre[1]);
        let (s, c) = self.yaw.sin_cos();
        [c * dx + s * dy, -s * dx + c * dy]
    }

    /// The point of the rectangle nearest `p` (`p` itself when inside).
    pub fn nearest_point(&self, p: [f64; 2]) -> [f64; 2] {
        let [u, v] = self.local(p);
        let (u, v) = (u.clamp(-self.half[0], self.half[0]), v.clamp(-self.half[1], self.half[1]));
        let (s, c) = self.yaw.sin_cos();
        [self.centre[0] + c * u - s * v, self.centre[1] + s * u + c * v]
    }

    /// Horizontal distance from `p` to the rectangle, 0 inside.
    pub fn distance_to(&self, p: [f64; 2]) -> f64 {
        let q = self.nearest_point(p);
        (p[0] - q[0]).hypot(p[1] - q[1])
    }

    /// The rectangle's corners, counter-clockwise.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let (s, c) = self.yaw.sin_cos();
        [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]].map(|[u, v]| {
            let (u, v) = (u * self.half[0], v * self.half[1]);
            [self.centre[0] + c * u - s * v, self.centre[1] + s * u + c * v]
        })
    }

    pub fn contains(&self, p: [f64; 2]) -> bool {
        let [u, v] = self.local(p);
        u.abs() <= self.half[0] && v.abs() <= self.half[1]
    }
}

/// An object whose box starts at most this far above its region's floor stands on the floor,
/// metres: our assumption, a little over a skirting board, so that legs and plinths count and
/// a cushion on a sofa (0.4 m up) or a picture on a wall does not.
const ON_FLOOR: f64 = 0.3;
/// Objects thinner than this along either floor axis are against a wall (a curtain, a picture,
/// a mirror, a towel, a wall-mounted screen), metres: our assumption; they do not narrow the
/// floor by more than the wall's own cell.
const MIN_OBSTACLE_DEPTH: f64 = 0.2;
/// Objects lower than this are stepped round by no robot's costmap either (a rug's edge, a
/// floor cushion), metres: our assumption, below a 2D lidar's usual mounting height.
const MIN_OBSTACLE_HEIGHT: f64 = 0.3;

impl Object {
    /// Whether the object stands in the robot's way: on the floor (its box's bottom within
    /// [`ON_FLOOR`] of `floor`, the height of its region's floor), at least
    /// [`MIN_OBSTACLE_DEPTH`] deep along both floor axes and [`MIN_OBSTACLE_HEIGHT`] tall.
    /// Such objects are obstacles in the true occupancy and a range sensor maps them; none
    /// blocks the camera's line of sight (docs/evaluation.md says why).
    pub fn obstructs(&self, floor: f64) -> bool {
        let bottom = self.position.z - self.size[2] / 2.0;
        bottom - floor <= ON_FLOOR && self.size[0].min(self.size[1]) >= MIN_OBSTACLE_DEPTH && self.size[2] >= MIN_OBSTACLE_HEIGHT
    }

    /// The rectangle the object's box covers on the floor.
    pub fn footprint(&self) -> Footprint {
        Footprint {
            centre: [self.position.x, self.position.y],
            half: [self.size[0].max(0.0) / 2.0, self.size[1].max(0.0) / 2.0],
            yaw: self.yaw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bed() -> Footprint {
        // 2 m by 1.6 m, long side along x
        Footprint { centre: [0.0, 0.0], half: [1.0, 0.8], yaw: 0.0 }
    }

    #[test]
    fn distance_is_to_the_edge_not_the_centre() {
        assert!((bed().distance_to([0.0, 1.7]) - 0.9).abs() < 1e-12);
        assert!((bed().distance_to([2.1, 0.0]) - 1.1).abs() < 1e-12);
        // beyond a corner: to the corner
        assert!((bed().distance_to([1.3, 1.2]) - 0.5).abs() < 1e-12);
        assert_eq!(bed().distance_to([0.3, 0.2]), 0.0);
    }

    #[test]
    fn a_turned_rectangle_turns_its_edges() {
        let turned = Footprint { yaw: std::f64::consts::FRAC_PI_2, ..bed() };
        // the long side now runs along y: 1.7 m up is 0.7 m past its end
        assert!((turned.distance_to([0.0, 1.7]) - 0.7).abs() < 1e-9);
        assert!((turned.distance_to([1.7, 0.0]) - 0.9).abs() < 1e-9);
        assert!(turned.contains([0.0, 0.95]) && !turned.contains([0.95, 0.0]));
        // its corners too: (1, 0.8) turned a quarter is (-0.8, 1)
        let corner = turned.corners()[2];
        assert!((corner[0] + 0.8).abs() < 1e-12 && (corner[1] - 1.0).abs() < 1e-12, "{corner:?}");
    }

    #[test]
    fn what_stands_on_the_floor_and_is_big_enough_is_in_the_way() {
        let object = |size: [f64; 3], z: f64| Object {
            id: 0,
            category: "x".into(),
            position: crate::scene::Point::new(0.0, 0.0, z),
            size,
            region: 0,
            yaw: 0.0,
        };
        assert!(object([2.0, 1.6, 0.6], 0.3).obstructs(0.0), "a bed");
        assert!(!object([0.4, 0.4, 0.2], 0.6).obstructs(0.0), "a cushion on a sofa, 0.5 m up");
        assert!(!object([0.4, 0.4, 0.2], 0.1).obstructs(0.0), "a floor cushion: too low");
        assert!(!object([0.8, 0.05, 0.6], 0.3).obstructs(0.0), "a picture: too thin");
        assert!(object([0.5, 0.5, 0.9], 2.95).obstructs(2.5), "a chair on an upper floor, judged by that floor");
    }
}
