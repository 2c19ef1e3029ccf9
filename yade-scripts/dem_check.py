# Yade's DEM on standard tests, for the Rust DEM to be checked against (tests/dem_yade.rs).
#
#   PACKING=reference-data/n1000/packing.txt OUT=reference-data/dem nice yade -x -n yade-scripts/dem_check.py
#
# Writes into OUT (atomically, as a whole directory):
#   two_spheres.csv   imposed kinematics of two spheres: approach, shear to the Coulomb limit,
#                     orbit (rotation of the contact), spin about the normal (twist), separation
#   sphere_wall.csv   the same for a sphere on a frictional zero-thickness box wall
#   drop.csv          a sphere dropped under gravity on a wall, with damping, to rest
#   oedometer.csv     the packing: isotropic stabilisation at 1e5 Pa, then an oedometric
#                     load-unload cycle of the top (ymax) wall, lateral and bottom walls fixed
#   run.json          provenance (Yade version, command, date, parameters)
#
# Variables: PACKING (required for the oedometer), OUT (required), SKIP_OEDOMETER=1 to skip it,
# OEDO_STRESSES (comma-separated top stresses in Pa, compressive positive; default
# 1e5,2e5,4e5,8e5,4e5,2e5,1e5), CHECK (iterations between equilibrium checks, 200).
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import twophase_common as tc  # noqa: E402
import twophase_yade as ty  # noqa: E402

from yade import utils  # noqa: E402

OUT = tc.env_str("OUT", required=True)
PACKING = tc.env_str("PACKING", None)
SKIP_OEDOMETER = tc.env_bool01("SKIP_OEDOMETER", False)
CHECK = tc.env_int("CHECK", 200)
STRESSES = [float(s) for s in tc.env_str("OEDO_STRESSES", "1e5,2e5,4e5,8e5,4e5,2e5,1e5").split(",")]

YOUNG, POISSON, DENSITY = 15e7, 0.4, 2600.0
F = tc.fmt


def vec(v):
    return [F(v[0]), F(v[1]), F(v[2])]


def kinematic_scene(wall):
    """Body 0: a fixed sphere (r = 0.5 at the origin) or a zero-thickness box wall at z = 0;
    body 1: a sphere moved with imposed velocities (all DOFs blocked)."""
    O.reset()
    O.materials.append(FrictMat(young=YOUNG, poisson=POISSON, frictionAngle=math.radians(30), density=DENSITY, label="s"))
    O.materials.append(FrictMat(young=YOUNG, poisson=POISSON, frictionAngle=math.radians(20), density=DENSITY, label="w"))
    if wall:
        O.bodies.append(utils.box(center=(0, 0, 0), extents=(5, 5, 0), fixed=True, material="w"))
        O.bodies.append(utils.sphere((0, 0, 0.5 + 0.002), 0.5, fixed=True, material="s"))
    else:
        O.bodies.append(utils.sphere((0, 0, 0), 0.5, fixed=True, material="s"))
        O.bodies.append(utils.sphere((0.9 + 0.002, 0, 0), 0.4, fixed=True, material="s"))
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
            [Ip2_FrictMat_FrictMat_FrictPhys()],
            [Law2_ScGeom_FrictPhys_CundallStrack()],
        ),
        NewtonIntegrator(damping=0.0),
    ]
    O.dt = 1e-4


def kinematics(step, wall, pos):
    """Imposed (velocity, angular velocity) of body 1 at a step; the same schedule is in
    tests/dem_yade.rs."""
    v = 0.05
    if wall:
        if step < 600:
            return (0, 0, -v), (0, 0, 0)
        if step < 1600:
            return (v, 0, 0), (0, 0, 0)
        if step < 2100:
            return (0, 0, 0), (0, 3.0, 0)
        if step < 2600:
            return (0, 0, 0), (0, 0, 5.0)
        return (0, 0, v), (0, 0, 0)
    if step < 600:
        return (-v, 0, 0), (0, 0, 0)
    if step < 1600:
        return (0, v, 0), (0, 0, 0)
    if step < 2600:
        w = 0.5  # orbit about z through body 0's centre
        return (-w * pos[1], w * pos[0], 0), (0, 0, 0)
    if step < 3100:
        n = pos / pos.norm()
        return (0, 0, 0), (5.0 * n[0], 5.0 * n[1], 5.0 * n[2])
    return (v, 0, 0), (0, 0, 0)


def run_kinematic(wall, steps):
    kinematic_scene(wall)
    rows = []
    for step in range(steps):
        b = O.bodies[1]
        vel, ang = kinematics(step, wall, b.state.pos)
        b.state.vel = Vector3(*vel)
        b.state.angVel = Vector3(*ang)
        O.step()
        i = O.interactions[0, 1] if O.interactions.has(0, 1) else None
        real = i is not None and i.isReal
        un = i.geom.penetrationDepth if real else float("nan")
        fn = i.phys.normalForce if real else Vector3(0, 0, 0)
        fs = i.phys.shearForce if real else Vector3(0, 0, 0)
        p = O.bodies[1].state.pos
        rows.append([str(step), str(int(real))] + vec(p) + [F(un)] + vec(fn) + vec(fs) + vec(O.forces.f(1)) + vec(O.forces.t(1)))
    header = "step,contact,x,y,z,penetration,fn_x,fn_y,fn_z,fs_x,fs_y,fs_z,f_x,f_y,f_z,t_x,t_y,t_z"
    return header + "\n" + "\n".join(",".join(r) for r in rows) + "\n"


def run_drop():
    O.reset()
    O.materials.append(FrictMat(young=YOUNG, poisson=POISSON, frictionAngle=math.radians(30), density=DENSITY, label="s"))
    O.bodies.append(utils.box(center=(0, 0, 0), extents=(5, 5, 0), fixed=True, material="s"))
    O.bodies.append(utils.sphere((0, 0, 1.0), 0.5, material="s"))
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
            [Ip2_FrictMat_FrictMat_FrictPhys()],
            [Law2_ScGeom_FrictPhys_CundallStrack()],
        ),
        NewtonIntegrator(damping=0.2, gravity=(0, 0, -9.81)),
    ]
    O.dt = 1e-4
    rows = []
    for step in range(30000):
        O.step()
        if step % 10 == 9:
            s = O.bodies[1].state
            i = O.interactions[0, 1] if O.interactions.has(0, 1) else None
            real = i is not None and i.isReal
            un = i.geom.penetrationDepth if real else float("nan")
            rows.append(",".join([str(step), F(s.pos[2]), F(s.vel[2]), F(un), F(O.forces.f(1)[2])]))
    return "step,z,vz,penetration,f_z\n" + "\n".join(rows) + "\n"


def run_oedometer(path):
    spheres = tc.read_packing(path)
    O.reset()
    O.materials.append(FrictMat(young=YOUNG, poisson=POISSON, frictionAngle=math.radians(30), density=DENSITY, label="spheres"))
    O.materials.append(FrictMat(young=YOUNG, poisson=POISSON, frictionAngle=0, density=0, label="frictionless"))
    mn = Vector3(*[min(s[a] - s[3] for s in spheres) for a in range(3)])
    mx = Vector3(*[max(s[a] + s[3] for s in spheres) for a in range(3)])
    O.bodies.append(aabbWalls((mn, mx), thickness=0, material="frictionless"))
    O.bodies.append([utils.sphere((s[0], s[1], s[2]), s[3], material="spheres") for s in spheres])
    triax = TriaxialStressController(internalCompaction=False, goal1=-1e5, goal2=-1e5, goal3=-1e5, max_vel=10, label="triax")
    O.engines = ty.example_dem_engines(triax)

    def settle(goals):
        it0 = O.iter
        while True:
            O.run(CHECK, True)
            unb = unbalancedForce()
            err = max(abs((g - triax.stress(k)[k // 2]) / g) for k, g in goals)
            if unb < 0.001 and err < 0.001:
                return O.iter - it0, unb
            if O.iter - it0 > 2000000:
                tc.die("no equilibrium after %d iterations (unbalanced %g, stress error %g)" % (O.iter - it0, unb, err))

    t0 = time.time()
    rows = []

    def record(stage, goal, iters, unb):
        s = [triax.stress(k)[k // 2] for k in range(6)]
        rows.append(",".join([stage, F(goal), str(iters), str(O.iter)] + [F(x) for x in s] + [F(x) for x in triax.strain] + [F(triax.porosity), F(unb), F(O.dt)]))

    iters, unb = settle([(k, -1e5) for k in range(6)])
    record("isotropic", 1e5, iters, unb)
    triax.height0, triax.width0, triax.depth0 = triax.height, triax.width, triax.depth
    triax.stressMask = 2
    triax.goal1 = triax.goal3 = 0
    for name in ["left", "right", "bottom", "back", "front"]:
        setattr(triax, "wall_%s_activated" % name, False)
    for k, sigma in enumerate(STRESSES):
        triax.goal2 = -sigma
        iters, unb = settle([(3, -sigma)])
        record("oedometer-%d" % k, sigma, iters, unb)
    header = "stage,goal,iterations,total_iterations,s_xmin,s_xmax,s_ymin,s_ymax,s_zmin,s_zmax,e_x,e_y,e_z,porosity,unbalanced,dt"
    return header + "\n" + "\n".join(rows) + "\n", time.time() - t0


out = tc.ResultsDir(OUT)
t0 = time.time()
out.write("two_spheres.csv", run_kinematic(False, 3600))
out.write("sphere_wall.csv", run_kinematic(True, 3100))
out.write("drop.csv", run_drop())
oedo_s = None
if not SKIP_OEDOMETER:
    if not PACKING:
        tc.die("PACKING is required for the oedometer (or SKIP_OEDOMETER=1)")
    text, oedo_s = run_oedometer(PACKING)
    out.write("oedometer.csv", text)
run = {
    "program": "yade",
    "yade_version": tc.yade_version(),
    "yade_package": "yade %s (Debian)" % tc.dpkg_version("yade"),
    "script": "yade-scripts/dem_check.py",
    "command": tc.command_line(["PACKING", "OUT", "SKIP_OEDOMETER", "OEDO_STRESSES", "CHECK"]),
    "date": tc.now_utc(),
    "machine": tc.machine(),
    "packing": PACKING,
    "material": {"young": YOUNG, "poisson": POISSON, "density": DENSITY, "sphere_friction_deg": 30, "wall_friction_deg_kinematic": 20, "wall_friction_deg_oedometer": 0},
    "oedometer": {"stresses": STRESSES, "check_interval": CHECK, "damping": 0.4, "max_vel": 10, "timestep_safety": 0.8, "timestep_interval": 100, "seconds": oedo_s},
    "seconds": time.time() - t0,
}
out.write("run.json", tc.write_json_text(run))
out.commit()
print("wrote %s" % OUT)
