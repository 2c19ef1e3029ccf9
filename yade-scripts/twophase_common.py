# Shared helpers for the twophase Yade scripts (run with `yade -x -n script.py`).
#
# Only the Python standard library is used here, so this module also imports outside Yade.
# The scripts add their own directory to sys.path (sys.argv[0], because Yade sets __file__ to
# /usr/bin/yade) and `import twophase_common`.

import datetime
import json
import math
import os
import platform
import shutil
import subprocess
import sys


def die(message, code=2):
    """Print a clear error message on stderr and exit non-zero (Yade passes sys.exit codes on)."""
    sys.stderr.write("error: %s\n" % message)
    sys.stderr.flush()
    sys.exit(code)


def env_str(name, default=None, required=False):
    value = os.environ.get(name)
    if value is None or value == "":
        if required:
            die("environment variable %s is required" % name)
        return default
    return value


def env_float(name, default=None, required=False):
    value = env_str(name, None, required)
    if value is None:
        return default
    try:
        x = float(value)
    except ValueError:
        die("environment variable %s=%r is not a number" % (name, value))
    if not math.isfinite(x):
        die("environment variable %s=%r is not finite" % (name, value))
    return x


def env_int(name, default=None, required=False):
    value = env_str(name, None, required)
    if value is None:
        return default
    try:
        return int(value)
    except ValueError:
        die("environment variable %s=%r is not an integer" % (name, value))


def env_bool01(name, default):
    value = env_str(name, None)
    if value is None:
        return default
    if value not in ("0", "1"):
        die("environment variable %s=%r must be 0 or 1" % (name, value))
    return value == "1"


def fmt(x):
    """Shortest round-trip text of a float (Python repr), so it reads back exactly."""
    return repr(float(x))


def read_packing(path):
    """Read a packing file: one sphere per line `x y z r`, whitespace separated; blank lines and
    lines starting with `#` are skipped.  Returns a list of (x, y, z, r) floats in file order.
    Any problem stops the script with a message naming the file, the line and the value."""
    if not os.path.isfile(path):
        die("packing file %s does not exist (or is not a regular file)" % path)
    spheres = []
    try:
        fh = open(path, "r", encoding="utf-8")
    except OSError as e:
        die("cannot open packing file %s: %s" % (path, e))
    with fh:
        for lineno, raw in enumerate(fh, start=1):
            text = raw.strip()
            if text == "" or text.startswith("#"):
                continue
            fields = text.split()
            if len(fields) != 4:
                die("%s:%d: expected 4 columns (x y z r), found %d: %r" % (path, lineno, len(fields), text))
            values = []
            for col, field in enumerate(fields, start=1):
                try:
                    v = float(field)
                except ValueError:
                    die("%s:%d: column %d: cannot parse %r as a number" % (path, lineno, col, field))
                if not math.isfinite(v):
                    die("%s:%d: column %d: %r is not finite" % (path, lineno, col, field))
                values.append(v)
            if values[3] <= 0.0:
                die("%s:%d: radius %r must be > 0" % (path, lineno, fields[3]))
            spheres.append(tuple(values))
    if len(spheres) < 4:
        die("%s: a packing needs at least 4 spheres, found %d" % (path, len(spheres)))
    return spheres


def command_line(env_names):
    """The command as it was run: the given environment variables (those that are set) followed
    by the process command line (`yade -x -n script.py`)."""
    try:
        with open("/proc/self/cmdline", "rb") as f:
            argv = [a.decode("utf-8", "replace") for a in f.read().split(b"\0") if a]
        # argv[0] is the Python interpreter running /usr/bin/yade; drop it.
        if len(argv) >= 2 and argv[1].endswith("yade"):
            argv = ["yade"] + argv[2:]
    except OSError:
        argv = ["yade", "-x", "-n"] + sys.argv
    env = ["%s=%s" % (n, os.environ[n]) for n in env_names if os.environ.get(n, "") != ""]
    return " ".join(env + argv)


def now_utc():
    return datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0).isoformat()


def yade_version():
    try:
        import yade.config
        return str(yade.config.version)
    except Exception:
        return "unknown"


def dpkg_version(package):
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", package],
                             capture_output=True, text=True, timeout=30)
        if out.returncode == 0 and out.stdout.strip():
            return out.stdout.strip()
    except Exception:
        pass
    return "unknown"


def cgal_version():
    """Yade's Debian build uses the distribution's header-only CGAL; the binary does not record
    its version, so report the installed libcgal-dev package (the one Debian built it with)."""
    v = dpkg_version("libcgal-dev")
    if v == "unknown":
        return "unknown (libcgal-dev not installed; Debian 12 builds Yade 2023.02a with CGAL 5.5.1)"
    return "%s (dpkg libcgal-dev; not recorded in the Yade binary)" % v


def machine():
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return "%s %s, %s, %d cpus" % (platform.system(), platform.machine(), model, os.cpu_count() or 0)


def load_average():
    """1-, 5- and 15-minute load averages (timings on a shared machine need them to be read)."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def write_json_text(obj):
    return json.dumps(obj, indent=2, sort_keys=False) + "\n"


def write_file_atomic(path, text):
    """Write `text` to `path` through a temporary file in the same directory and a rename."""
    path = os.path.abspath(path)
    d = os.path.dirname(path)
    if d and not os.path.isdir(d):
        os.makedirs(d, exist_ok=True)
    tmp = os.path.join(d, ".%s.tmp%d" % (os.path.basename(path), os.getpid()))
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class ResultsDir:
    """Collects the files of a results directory in a temporary sibling directory and moves it
    into place only at `commit()`, so a failed run never leaves a half-written directory.
    An existing directory at `out` is replaced (it is removed only after the new one is complete).
    """

    def __init__(self, out):
        self.out = os.path.abspath(out)
        parent = os.path.dirname(self.out)
        if not os.path.isdir(parent):
            os.makedirs(parent, exist_ok=True)
        if os.path.exists(self.out) and not os.path.isdir(self.out):
            die("OUT=%s exists and is not a directory" % out)
        self.tmp = os.path.join(parent, ".%s.tmp%d" % (os.path.basename(self.out), os.getpid()))
        if os.path.exists(self.tmp):
            shutil.rmtree(self.tmp)
        os.makedirs(self.tmp)
        self.done = False

    def path(self, name):
        return os.path.join(self.tmp, name)

    def write(self, name, text):
        with open(self.path(name), "w", encoding="utf-8") as f:
            f.write(text)

    def commit(self):
        old = None
        if os.path.exists(self.out):
            old = os.path.join(os.path.dirname(self.out),
                               ".%s.old%d" % (os.path.basename(self.out), os.getpid()))
            os.rename(self.out, old)
        os.rename(self.tmp, self.out)
        if old is not None:
            shutil.rmtree(old)
        self.done = True

    def abandon(self):
        if not self.done and os.path.exists(self.tmp):
            shutil.rmtree(self.tmp, ignore_errors=True)


def schedule_from_env():
    """The example's pg schedule and normalisation, from the environment.

    Returns a dict: pc_start, pc_step, pc_end, gamma, norm_length (+ source), pc_norm_length
    (+ source); norm lengths that are None are filled in by `fill_norm_lengths`."""
    s = {
        "pc_start": env_float("PC_START", 1e-5),
        "pc_step": env_float("PC_STEP", 0.1),
        "pc_end": env_float("PC_END", 15.0),
        "gamma": env_float("SURFACE_TENSION", 10.0),
        "norm_length": env_float("NORM_LENGTH", None),
        "pc_norm_length": env_float("PC_NORM_LENGTH", None),
    }
    if s["pc_step"] <= 0:
        die("PC_STEP=%r must be > 0" % s["pc_step"])
    if s["gamma"] <= 0:
        die("SURFACE_TENSION=%r must be > 0" % s["gamma"])
    for k in ("norm_length", "pc_norm_length"):
        if s[k] is not None and s[k] <= 0:
            die("%s=%r must be > 0" % (k.upper(), s[k]))
    return s


def fill_norm_lengths(s, spheres):
    radii = [sp[3] for sp in spheres]
    n = len(radii)
    r_min, r_max = min(radii), max(radii)
    s["r_min"], s["r_max"] = r_min, r_max
    # the example's "meanDiameter" (last + first sphere radius)/2 = (r_min + r_max)/2, a RADIUS
    s["example_mean_diameter"] = (r_max + r_min) / 2.0
    s["number_mean_diameter"] = sum(2.0 * r for r in radii) / n
    if s["norm_length"] is None:
        s["norm_length"] = s["example_mean_diameter"]
        s["norm_length_source"] = "default: the example's meanDiameter (r_max + r_min)/2 of the packing (a radius)"
    else:
        s["norm_length_source"] = "NORM_LENGTH environment variable"
    if s["pc_norm_length"] is None:
        s["pc_norm_length"] = s["number_mean_diameter"]
        s["pc_norm_length_source"] = "default: number-mean sphere diameter sum(2 r_i)/N (file order)"
    else:
        s["pc_norm_length_source"] = "PC_NORM_LENGTH environment variable"
    return s


def schedule_values(s):
    """pg values: numpy.arange(PC_START, PC_END, PC_STEP), exactly as the example's loop."""
    import numpy
    return [float(pg) for pg in numpy.arange(s["pc_start"], s["pc_end"], s["pc_step"])]


def schedule_json(s, n_steps):
    d = dict(s)
    d["n_steps"] = n_steps
    d["formula"] = ("for pg in numpy.arange(PC_START, PC_END, PC_STEP): "
                    "bndCondValue = [0,0,(-1.0)*pg*gamma/NORM_LENGTH,0,0,0]; invasion(); "
                    "pc = pg*gamma/NORM_LENGTH; pc_norm = pc*PC_NORM_LENGTH/gamma")
    return d
