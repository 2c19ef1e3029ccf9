//! One contact: its geometry (Yade's `ScGeom`, as `Ig2_Sphere_Sphere_ScGeom` and
//! `Ig2_Box_Sphere_ScGeom` fill it) and the linear elastic–plastic law
//! `Law2_ScGeom_FrictPhys_CundallStrack`.
//!
//! Pure functions on one contact's state and the two bodies' kinematics; they know nothing of
//! the neighbour lists or the integrator.
//!
//! Conventions (Yade's): body 1 is the lower sphere id, or the wall in a sphere–wall contact;
//! the normal points from body 1 to body 2; the penetration depth is positive when the bodies
//! overlap; the returned force is the force **on body 1** (body 2 gets its opposite).

use super::material::ContactPhysics;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// The persistent state of a contact between two bodies.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactState {
    /// True while the contact exists (created when the bodies touch, erased when they separate).
    pub active: bool,
    /// Stiffnesses and friction, fixed at creation.
    pub phys: ContactPhysics,
    /// Unit normal, body 1 → body 2, from the last step.
    pub normal: V3,
    /// Penetration depth of the last step (> 0 when overlapping).
    pub penetration: f64,
    /// Incremental shear force (Yade's `shearForce`), in the tangent plane.
    pub shear_force: V3,
}

impl ContactState {
    /// Normal force `kn · max(un, 0) · n` of the last step (Yade's `normalForce`).
    #[inline]
    pub fn normal_force(&self) -> V3 {
        self.normal * (self.phys.kn * self.penetration.max(0.0))
    }
}

/// Kinematics of one body at the current step: velocities are those of the leapfrog half step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    pub vel: V3,
    pub ang_vel: V3,
}

/// The geometry of a contact at this step, as `ScGeom::precompute` leaves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScGeom {
    pub normal: V3,
    pub penetration: f64,
    /// `n_old × n_new`: rotates the shear force with the contact plane (zero on a new contact).
    pub orthonormal_axis: V3,
    /// `dt · ½ n_old·(ω1 + ω2) · n_old`: twist of the contact about its old normal.
    pub twist_axis: V3,
    /// Relative tangential displacement of body 2 w.r.t. body 1 during this step.
    pub shear_increment: V3,
    /// Lever arm from body 1's centre to the contact point along `n` (`r1 − un/2`).
    pub lever1: f64,
    /// Lever arm from body 2's centre (`r2 − un/2`).
    pub lever2: f64,
}

/// Rotation terms of `ScGeom::precompute` from the stored (old) normal to the new one.
#[inline]
fn rotation_axes(state: &ContactState, new_normal: &V3, w1: &V3, w2: &V3, dt: f64) -> (V3, V3) {
    if state.active {
        let old = &state.normal;
        let orthonormal = old.cross(new_normal);
        let angle = dt * 0.5 * old.dot(&(w1 + w2));
        (orthonormal, old * angle)
    } else {
        (V3::zeros(), V3::zeros())
    }
}

/// Geometry of a sphere–sphere contact (`Ig2_Sphere_Sphere_ScGeom`, with Yade's default
/// `avoidGranularRatcheting = true`): the relative velocity scales the translational part by
/// `α = (r1 + r2)/(r1 + r2 − un)` and takes the rotational part at the full radii.
///
/// Returns `None` when an inactive pair does not touch (`(r1 + r2)² < d²`); an active pair always
/// gets a geometry (the law erases it when `un < 0`). With `with_shear` false (a frictionless
/// contact, whose shear force is always zero) the rotation and shear terms are left at zero.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn sphere_sphere_geometry(
    state: &ContactState,
    x1: &V3,
    r1: f64,
    k1: &Kinematics,
    x2: &V3,
    r2: f64,
    k2: &Kinematics,
    dt: f64,
    with_shear: bool,
) -> Option<ScGeom> {
    let branch = x2 - x1;
    let dist2 = branch.norm_squared();
    if !state.active {
        let reach = r1 + r2;
        if reach * reach - dist2 < 0.0 {
            return None;
        }
    }
    let dist = dist2.sqrt();
    let inv_dist = 1.0 / dist;
    let normal = branch * inv_dist;
    let penetration = r1 + r2 - dist;
    if !with_shear {
        return Some(ScGeom {
            normal,
            penetration,
            orthonormal_axis: V3::zeros(),
            twist_axis: V3::zeros(),
            shear_increment: V3::zeros(),
            lever1: r1 - 0.5 * penetration,
            lever2: r2 - 0.5 * penetration,
        });
    }
    let (orthonormal_axis, twist_axis) =
        rotation_axes(state, &normal, &k1.ang_vel, &k2.ang_vel, dt);
    // α = (r1 + r2)/(r1 + r2 − un), and r1 + r2 − un is the distance
    let alpha = (r1 + r2) * inv_dist;
    let mut rel = (k2.vel - k1.vel) * alpha + k2.ang_vel.cross(&(normal * -r2))
        - k1.ang_vel.cross(&(normal * r1));
    rel -= normal * normal.dot(&rel);
    Some(ScGeom {
        normal,
        penetration,
        orthonormal_axis,
        twist_axis,
        shear_increment: rel * dt,
        lever1: r1 - 0.5 * penetration,
        lever2: r2 - 0.5 * penetration,
    })
}

/// An axis-aligned wall plane: coordinate `position` along `axis`, inward normal `inward · e_axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallPlane {
    pub axis: usize,
    /// +1 for a min wall, −1 for a max wall.
    pub inward: f64,
    pub position: f64,
    /// Wall velocity along `axis`.
    pub velocity: f64,
}

/// Geometry of a wall–sphere contact as `Ig2_Box_Sphere_ScGeom` computes it for a zero-thickness
/// box whose face covers the sphere's projection: the wall is body 1, the normal is the wall's
/// inward normal, both reference radii are the sphere radius, and the relative velocity is taken
/// at the contact point (`avoidGranularRatcheting = false` on this path), the midpoint between
/// the sphere's projection on the plane and its deepest point.
///
/// The wall acts as a half-space: a centre past the plane still gets the inward normal (Yade's
/// box would flip it; that only happens in a blown-up simulation).
#[inline]
pub fn wall_sphere_geometry(
    state: &ContactState,
    wall: &WallPlane,
    x: &V3,
    r: f64,
    k: &Kinematics,
    dt: f64,
    with_shear: bool,
) -> Option<ScGeom> {
    let distance = wall.inward * (x[wall.axis] - wall.position);
    let penetration = r - distance;
    if !state.active && penetration < 0.0 {
        return None;
    }
    let mut normal = V3::zeros();
    normal[wall.axis] = wall.inward;
    // contact point relative to the sphere centre: −(r − un/2)·n
    let lever = r - 0.5 * penetration;
    if !with_shear {
        return Some(ScGeom {
            normal,
            penetration,
            orthonormal_axis: V3::zeros(),
            twist_axis: V3::zeros(),
            shear_increment: V3::zeros(),
            lever1: lever,
            lever2: lever,
        });
    }
    let (orthonormal_axis, twist_axis) =
        rotation_axes(state, &normal, &V3::zeros(), &k.ang_vel, dt);
    let c2x = normal * -lever;
    let mut wall_vel = V3::zeros();
    wall_vel[wall.axis] = wall.velocity;
    let mut rel = (k.vel + k.ang_vel.cross(&c2x)) - wall_vel;
    rel -= normal * normal.dot(&rel);
    Some(ScGeom {
        normal,
        penetration,
        orthonormal_axis,
        twist_axis,
        shear_increment: rel * dt,
        lever1: lever,
        lever2: lever,
    })
}

/// One step of a frictionless wall–sphere contact (`tan φ = 0`), fused: the geometry of
/// [`wall_sphere_geometry`] without shear terms, then [`cundall_strack`], whose shear force is
/// then zero and whose torques vanish (the force is along the normal). Returns the normal force
/// on the wall along its axis (`−kn un · inward`; the sphere receives the opposite), or `None`
/// when the pair does not touch or the contact opens (then erased).
///
/// `new_phys` gives the physics of a contact created at this step; it must be frictionless.
#[inline]
pub fn wall_sphere_frictionless_step(
    state: &mut ContactState,
    wall: &WallPlane,
    x: &V3,
    r: f64,
    new_phys: impl FnOnce() -> ContactPhysics,
) -> Option<f64> {
    let distance = wall.inward * (x[wall.axis] - wall.position);
    let penetration = r - distance;
    if penetration < 0.0 {
        if state.active {
            *state = ContactState::default();
        }
        return None;
    }
    if !state.active {
        state.active = true;
        state.phys = new_phys();
        state.shear_force = V3::zeros();
    }
    let mut normal = V3::zeros();
    normal[wall.axis] = wall.inward;
    state.normal = normal;
    state.penetration = penetration;
    Some(-(wall.inward * (state.phys.kn * penetration.max(0.0))))
}

/// Forces of one step of a contact, with the torques they exert.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// Force on body 1 (`−Fn − Fs`); body 2 receives `−force`.
    pub force: V3,
    /// Torque on body 1: `(r1 − un/2) n × force`.
    pub torque1: V3,
    /// Torque on body 2: `(r2 − un/2) n × force`.
    pub torque2: V3,
}

/// `Law2_ScGeom_FrictPhys_CundallStrack` on a geometry: erases the contact when `un < 0`
/// (returns `None`), else updates the normal force `kn·un·n`, rotates the stored shear force
/// with the contact (`Fs −= Fs × orthonormal_axis; Fs −= Fs × twist_axis`), adds
/// `−ks·Δus`, caps it at the Coulomb limit `|Fn| tan φ`, and returns the forces and torques
/// (Yade's `sphericalBodies` branch: lever arms from the radii).
///
/// `new_phys` gives the physics of a contact being created at this step.
#[inline]
pub fn cundall_strack(
    state: &mut ContactState,
    geom: &ScGeom,
    new_phys: impl FnOnce() -> ContactPhysics,
) -> Option<ContactForce> {
    if geom.penetration < 0.0 {
        *state = ContactState::default();
        return None;
    }
    if !state.active {
        state.active = true;
        state.phys = new_phys();
        state.shear_force = V3::zeros();
    }
    let phys = state.phys;
    let normal_force = geom.normal * (phys.kn * geom.penetration.max(0.0));
    state.normal = geom.normal;
    state.penetration = geom.penetration;
    if phys.tan_phi == 0.0 {
        // Coulomb limit zero: Yade scales any trial shear force to nothing
        state.shear_force = V3::zeros();
        let force = -normal_force;
        let nxf = geom.normal.cross(&force);
        return Some(ContactForce {
            force,
            torque1: nxf * geom.lever1,
            torque2: nxf * geom.lever2,
        });
    }
    let mut shear = state.shear_force;
    shear -= shear.cross(&geom.orthonormal_axis);
    shear -= shear.cross(&geom.twist_axis);
    shear -= geom.shear_increment * phys.ks;
    let max_fs = normal_force.norm_squared() * (phys.tan_phi * phys.tan_phi);
    let fs2 = shear.norm_squared();
    if fs2 > max_fs {
        if max_fs == 0.0 {
            // frictionless (or unloaded) contact: Yade's ratio is 0
            shear = V3::zeros();
        } else {
            shear *= (max_fs / fs2).sqrt();
        }
    }
    state.shear_force = shear;
    let force = -normal_force - shear;
    let nxf = geom.normal.cross(&force);
    Some(ContactForce {
        force,
        torque1: nxf * geom.lever1,
        torque2: nxf * geom.lever2,
    })
}

/// One step of a sphere–sphere contact, fused: [`sphere_sphere_geometry`] then
/// [`cundall_strack`], written out in scalars (the split functions stay as the readable
/// reference, and a test holds the two to round-off). Two rearrangements save operations and
/// change only the round-off: the rotational relative velocity as `n × (r1 ω1 + r2 ω2)`, and
/// the Coulomb limit from `(kn un)²` instead of `|Fn|²`. The DEM's four-lane kernel
/// (`contact_lanes.rs`) performs exactly these operations, and a test holds it to the same bits.
///
/// `new_phys` gives the physics of a contact created at this step.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn sphere_sphere_step(
    state: &mut ContactState,
    x1: &V3,
    r1: f64,
    k1: &Kinematics,
    x2: &V3,
    r2: f64,
    k2: &Kinematics,
    dt: f64,
    new_phys: impl FnOnce() -> ContactPhysics,
) -> Option<ContactForce> {
    let (bx, by, bz) = (x2.x - x1.x, x2.y - x1.y, x2.z - x1.z);
    let dist2 = bx * bx + by * by + bz * bz;
    let was_active = state.active;
    if !was_active {
        let reach = r1 + r2;
        if reach * reach - dist2 < 0.0 {
            return None;
        }
    }
    let dist = dist2.sqrt();
    let inv = 1.0 / dist;
    let (nx, ny, nz) = (bx * inv, by * inv, bz * inv);
    let pen = r1 + r2 - dist;
    if pen < 0.0 {
        *state = ContactState::default();
        return None;
    }
    if !was_active {
        state.active = true;
        state.phys = new_phys();
        state.shear_force = V3::zeros();
    }
    let phys = state.phys;
    let fn_mag = phys.kn * pen;
    let (fnx, fny, fnz) = (nx * fn_mag, ny * fn_mag, nz * fn_mag);
    let (mut sx, mut sy, mut sz) = (0.0, 0.0, 0.0);
    if phys.tan_phi != 0.0 {
        let (w1, w2) = (&k1.ang_vel, &k2.ang_vel);
        if was_active {
            let o = state.normal;
            // orthonormal axis o × n, twist axis ½ dt (o·(ω1 + ω2)) o
            let (ox, oy, oz) = (
                o.y * nz - o.z * ny,
                o.z * nx - o.x * nz,
                o.x * ny - o.y * nx,
            );
            let angle =
                dt * 0.5 * (o.x * (w1.x + w2.x) + o.y * (w1.y + w2.y) + o.z * (w1.z + w2.z));
            let (tx, ty, tz) = (o.x * angle, o.y * angle, o.z * angle);
            let f = state.shear_force;
            let (mut fx, mut fy, mut fz) = (f.x, f.y, f.z);
            let (cx, cy, cz) = (fy * oz - fz * oy, fz * ox - fx * oz, fx * oy - fy * ox);
            fx -= cx;
            fy -= cy;
            fz -= cz;
            let (cx, cy, cz) = (fy * tz - fz * ty, fz * tx - fx * tz, fx * ty - fy * tx);
            sx = fx - cx;
            sy = fy - cy;
            sz = fz - cz;
        }
        // ratcheting-free relative velocity: α (v2 − v1) + ω2 × (−r2 n) − ω1 × (r1 n), as
        // α (v2 − v1) + n × (r1 ω1 + r2 ω2)
        let alpha = (r1 + r2) * inv;
        let (qx, qy, qz) = (
            r1 * w1.x + r2 * w2.x,
            r1 * w1.y + r2 * w2.y,
            r1 * w1.z + r2 * w2.z,
        );
        let mut rx = (k2.vel.x - k1.vel.x) * alpha + (ny * qz - nz * qy);
        let mut ry = (k2.vel.y - k1.vel.y) * alpha + (nz * qx - nx * qz);
        let mut rz = (k2.vel.z - k1.vel.z) * alpha + (nx * qy - ny * qx);
        let dn = nx * rx + ny * ry + nz * rz;
        rx -= nx * dn;
        ry -= ny * dn;
        rz -= nz * dn;
        let dt_ks = dt * phys.ks;
        sx -= rx * dt_ks;
        sy -= ry * dt_ks;
        sz -= rz * dt_ks;
        // |Fn|² = (kn un)², n being a unit vector
        let max_fs = (fn_mag * fn_mag) * (phys.tan_phi * phys.tan_phi);
        let fs2 = sx * sx + sy * sy + sz * sz;
        if fs2 > max_fs {
            let k = (max_fs / fs2).sqrt();
            sx *= k;
            sy *= k;
            sz *= k;
        }
    }
    state.normal = V3::new(nx, ny, nz);
    state.penetration = pen;
    state.shear_force = V3::new(sx, sy, sz);
    let (fx, fy, fz) = (-fnx - sx, -fny - sy, -fnz - sz);
    let (cx, cy, cz) = (ny * fz - nz * fy, nz * fx - nx * fz, nx * fy - ny * fx);
    let (l1, l2) = (r1 - 0.5 * pen, r2 - 0.5 * pen);
    Some(ContactForce {
        force: V3::new(fx, fy, fz),
        torque1: V3::new(cx * l1, cy * l1, cz * l1),
        torque2: V3::new(cx * l2, cy * l2, cz * l2),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn phys() -> ContactPhysics {
        ContactPhysics {
            kn: 1e6,
            ks: 4e5,
            tan_phi: 0.5,
        }
    }

    fn still() -> Kinematics {
        Kinematics::default()
    }

    #[test]
    fn no_geometry_for_separated_new_pair() {
        let s = ContactState::default();
        let g = sphere_sphere_geometry(
            &s,
            &V3::zeros(),
            1.0,
            &still(),
            &V3::new(2.0001, 0.0, 0.0),
            1.0,
            &still(),
            1e-3,
            true,
        );
        assert!(g.is_none());
    }

    #[test]
    fn normal_force_is_kn_times_overlap() {
        let mut s = ContactState::default();
        let g = sphere_sphere_geometry(
            &s,
            &V3::zeros(),
            1.0,
            &still(),
            &V3::new(0.0, 1.99, 0.0),
            1.0,
            &still(),
            1e-3,
            true,
        )
        .unwrap();
        assert_relative_eq!(g.penetration, 0.01, max_relative = 1e-12);
        let f = cundall_strack(&mut s, &g, phys).unwrap();
        // body 1 is pushed away from body 2 (−y)
        assert_relative_eq!(f.force, V3::new(0.0, -1e4, 0.0), max_relative = 1e-10);
        assert!(s.active);
        assert_eq!(f.torque1, V3::zeros());
    }

    #[test]
    fn shear_spring_accumulates_then_slides_at_coulomb_limit() {
        let mut s = ContactState::default();
        let x1 = V3::zeros();
        let x2 = V3::new(1.99, 0.0, 0.0);
        let dt = 1e-3;
        let v = 0.01; // body 2 slides along +y
        let k2 = Kinematics {
            vel: V3::new(0.0, v, 0.0),
            ang_vel: V3::zeros(),
        };
        // first step: the shear force is −ks·Δu on the stored (body-1) convention
        let g = sphere_sphere_geometry(&s, &x1, 1.0, &still(), &x2, 1.0, &k2, dt, true).unwrap();
        let alpha = 2.0 / 1.99;
        let f = cundall_strack(&mut s, &g, phys).unwrap();
        assert_relative_eq!(
            s.shear_force[1],
            -4e5 * v * alpha * dt,
            max_relative = 1e-12
        );
        // body 1 is dragged along +y by body 2
        assert!(f.force[1] > 0.0);
        // torque on body 1 about z: lever (r1 − un/2) along +x times force +y → +z
        assert_relative_eq!(
            f.torque1[2],
            (1.0 - 0.005) * f.force[1],
            max_relative = 1e-12
        );
        // keep sliding: the shear force saturates at tan φ · |Fn|
        for _ in 0..10_000 {
            let g =
                sphere_sphere_geometry(&s, &x1, 1.0, &still(), &x2, 1.0, &k2, dt, true).unwrap();
            cundall_strack(&mut s, &g, phys).unwrap();
        }
        let fnorm = s.normal_force().norm();
        assert_relative_eq!(s.shear_force.norm(), 0.5 * fnorm, max_relative = 1e-12);
    }

    #[test]
    fn shear_force_rotates_with_the_contact() {
        // the pair rotates rigidly about z by a small angle per step; the shear force, initially
        // along y, must follow the contact (no new shear from a rigid rotation).
        let mut s = ContactState::default();
        let dt = 1.0;
        let mut theta: f64 = 0.0;
        let omega = 1e-4; // rad per step
        let place = |t: f64| V3::new(1.99 * t.cos(), 1.99 * t.sin(), 0.0);
        let g = sphere_sphere_geometry(
            &s,
            &V3::zeros(),
            1.0,
            &still(),
            &place(theta),
            1.0,
            &still(),
            dt,
            true,
        )
        .unwrap();
        cundall_strack(&mut s, &g, phys).unwrap();
        s.shear_force = V3::new(0.0, 100.0, 0.0);
        // rigid rotation: both bodies spin at ω, body 2 translates tangentially at ω·d
        let spin = Kinematics {
            vel: V3::zeros(),
            ang_vel: V3::new(0.0, 0.0, omega),
        };
        for _ in 0..5000 {
            theta += omega;
            let x2 = place(theta);
            let t = V3::new(-theta.sin(), theta.cos(), 0.0);
            let k2 = Kinematics {
                vel: t * (omega * 1.99),
                ang_vel: V3::new(0.0, 0.0, omega),
            };
            let g = sphere_sphere_geometry(&s, &V3::zeros(), 1.0, &spin, &x2, 1.0, &k2, dt, true)
                .unwrap();
            cundall_strack(&mut s, &g, phys).unwrap();
        }
        let t = V3::new(-theta.sin(), theta.cos(), 0.0);
        // direction follows the tangent to first order per step (Yade's approximate rotation)
        assert_relative_eq!(s.shear_force.normalize().dot(&t), 1.0, epsilon = 1e-6);
        assert_relative_eq!(s.shear_force.norm(), 100.0, max_relative = 1e-3);
    }

    #[test]
    fn twist_rotates_shear_about_the_normal() {
        let mut s = ContactState::default();
        let x2 = V3::new(1.99, 0.0, 0.0);
        let g = sphere_sphere_geometry(
            &s,
            &V3::zeros(),
            1.0,
            &still(),
            &x2,
            1.0,
            &still(),
            1.0,
            true,
        )
        .unwrap();
        cundall_strack(&mut s, &g, phys).unwrap();
        s.shear_force = V3::new(0.0, 100.0, 0.0);
        // both spheres spin about the normal (x): no slip, the shear force turns with them
        let w = 1e-3;
        let k = Kinematics {
            vel: V3::zeros(),
            ang_vel: V3::new(w, 0.0, 0.0),
        };
        let g = sphere_sphere_geometry(&s, &V3::zeros(), 1.0, &k, &x2, 1.0, &k, 1.0, true).unwrap();
        cundall_strack(&mut s, &g, phys).unwrap();
        // Fs −= Fs × (w n): y-component force turns towards +z
        assert_relative_eq!(s.shear_force[2], 100.0 * w, max_relative = 1e-12);
    }

    #[test]
    fn separation_erases_the_contact() {
        let mut s = ContactState::default();
        let g = sphere_sphere_geometry(
            &s,
            &V3::zeros(),
            1.0,
            &still(),
            &V3::new(1.9, 0.0, 0.0),
            1.0,
            &still(),
            1.0,
            true,
        )
        .unwrap();
        cundall_strack(&mut s, &g, phys).unwrap();
        let g = sphere_sphere_geometry(
            &s,
            &V3::zeros(),
            1.0,
            &still(),
            &V3::new(2.1, 0.0, 0.0),
            1.0,
            &still(),
            1.0,
            true,
        )
        .expect("an active contact always gets a geometry");
        assert!(cundall_strack(&mut s, &g, phys).is_none());
        assert!(!s.active);
    }

    #[test]
    fn wall_contact_normal_and_lever() {
        let s = ContactState::default();
        let wall = WallPlane {
            axis: 2,
            inward: -1.0,
            position: 10.0,
            velocity: 0.0,
        };
        let g = wall_sphere_geometry(&s, &wall, &V3::new(1.0, 2.0, 9.6), 0.5, &still(), 1.0, true)
            .unwrap();
        assert_relative_eq!(g.penetration, 0.1, max_relative = 1e-12);
        assert_eq!(g.normal, V3::new(0.0, 0.0, -1.0));
        assert_relative_eq!(g.lever2, 0.45, max_relative = 1e-12);
        let far =
            wall_sphere_geometry(&s, &wall, &V3::new(1.0, 2.0, 9.4), 0.5, &still(), 1.0, true);
        assert!(far.is_none());
    }

    #[test]
    fn rolling_sphere_on_wall_has_no_slip() {
        // a sphere rolling without slip on a floor: v = ω × (−r n) relative velocity at contact 0
        let s = ContactState::default();
        let wall = WallPlane {
            axis: 2,
            inward: 1.0,
            position: 0.0,
            velocity: 0.0,
        };
        let r = 0.5;
        let pen = 0.001;
        let lever = r - 0.5 * pen;
        let w = 2.0;
        let k = Kinematics {
            vel: V3::new(w * lever, 0.0, 0.0),
            ang_vel: V3::new(0.0, w, 0.0),
        };
        let g = wall_sphere_geometry(&s, &wall, &V3::new(0.0, 0.0, r - pen), r, &k, 1e-3, true)
            .unwrap();
        assert!(g.shear_increment.norm() < 1e-15);
    }

    #[test]
    fn frictionless_wall_step_matches_geometry_plus_law() {
        let phys = ContactPhysics {
            kn: 3e6,
            ks: 1e6,
            tan_phi: 0.0,
        };
        for (k, z) in [9.2, 9.55, 9.62, 9.7, 9.4, 9.58].into_iter().enumerate() {
            for inward in [1.0, -1.0] {
                let wall = WallPlane {
                    axis: k % 3,
                    inward,
                    position: 10.0 * inward.min(0.0).abs() + 0.2 * inward,
                    velocity: 0.1,
                };
                let mut x = V3::new(0.3, -0.2, 0.1);
                x[wall.axis] = if inward > 0.0 { z - 9.0 } else { z };
                let mut a = ContactState::default();
                if k % 2 == 1 {
                    a.active = true;
                    a.phys = phys;
                    a.normal[wall.axis] = inward;
                }
                let mut b = a;
                let k = Kinematics {
                    vel: V3::new(0.1, 0.2, 0.3),
                    ang_vel: V3::new(-1.0, 2.0, 0.5),
                };
                let full = wall_sphere_geometry(&a, &wall, &x, 0.5, &k, 1e-3, false)
                    .and_then(|g| cundall_strack(&mut a, &g, || phys));
                let fast = wall_sphere_frictionless_step(&mut b, &wall, &x, 0.5, || phys);
                assert_eq!(a, b);
                assert_eq!(full.is_some(), fast.is_some());
                if let (Some(f), Some(fw)) = (full, fast) {
                    assert_eq!(f.force[wall.axis].to_bits(), fw.to_bits());
                    for c in 0..3 {
                        if c != wall.axis {
                            assert_eq!(f.force[c], 0.0);
                        }
                    }
                    assert_eq!(f.torque2, V3::zeros());
                }
            }
        }
    }

    #[test]
    fn fused_kernel_matches_geometry_plus_law() {
        let mut seed = 99u64;
        let mut u = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for case in 0..2000 {
            let r1 = 0.3 + u().abs();
            let r2 = 0.3 + u().abs();
            let dir = V3::new(u(), u(), u()).normalize();
            let x1 = V3::new(u(), u(), u());
            let x2 = x1 + dir * ((r1 + r2) * (1.0 - 0.01 * u().abs()));
            let mut k = |s: f64| Kinematics {
                vel: V3::new(u() * s, u() * s, u() * s),
                ang_vel: V3::new(u() * s, u() * s, u() * s),
            };
            let (k1, k2) = (k(0.1), k(0.1));
            let mut phys_c = phys();
            if case % 5 == 0 {
                phys_c.tan_phi = 0.0;
            }
            let mut a = ContactState::default();
            if case % 2 == 1 {
                a.active = true;
                a.phys = phys_c;
                a.normal = (dir + V3::new(u(), u(), u()) * 0.01).normalize();
                a.shear_force = V3::new(u(), u(), u()) * 30.0;
            }
            let mut b = a;
            let g =
                sphere_sphere_geometry(&a, &x1, r1, &k1, &x2, r2, &k2, 1e-3, phys_c.tan_phi != 0.0)
                    .unwrap();
            let fa = cundall_strack(&mut a, &g, || phys_c).unwrap();
            let fb =
                sphere_sphere_step(&mut b, &x1, r1, &k1, &x2, r2, &k2, 1e-3, || phys_c).unwrap();
            let close = |p: V3, q: V3| (p - q).norm() <= 1e-13 * (1.0 + p.norm());
            assert!(
                close(fa.force, fb.force),
                "case {case}: {:?} vs {:?}",
                fa.force,
                fb.force
            );
            assert!(close(fa.torque1, fb.torque1), "case {case}");
            assert!(close(fa.torque2, fb.torque2), "case {case}");
            assert!(close(a.shear_force, b.shear_force), "case {case}");
            assert_eq!(a.active, b.active);
        }
    }
}
