"""Builds tests/data/hostile_missions/: one hostile mission per case and expected.tsv
(file, a substring its one-line error must contain). Rerun after editing a case:
``.venv/bin/python tests/data/hostile_missions/make_corpus.py``."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
OUT = ROOT / "tests/data/hostile_missions"
OUT.mkdir(parents=True, exist_ok=True)
BASE = (ROOT / "mission_configs/paper-circle.yaml").read_text()
BETA = "beta: [0.7853981633974483, 0.7853981633974483]"
V1 = "  - {name: quad1, airframe: x500, cable_length: 1.0, yaw: 0.0}\n"
V2 = "  - {name: quad2, airframe: x500, cable_length: 1.0, yaw: 0.0}\n"


def rep(old, new, base=BASE):
    assert old in base, old
    return base.replace(old, new, 1)


cases = {}  # name -> (bytes or str, expected substring in the one line)


def add(name, text, expect):
    assert name not in cases
    cases[name] = (text, expect)


# --- bad types
add("type-duration-string", rep("duration_s: 30.0", "duration_s: thirty"), "duration_s: expected")
add("type-radius-quoted", rep("radius: 2.0 ", "radius: '2.0' "), "trajectory.radius")
add("type-radius-bool", rep("radius: 2.0 ", "radius: true "), "trajectory.radius")
add("type-radius-list", rep("radius: 2.0 ", "radius: [2.0] "), "trajectory.radius")
add(
    "type-center-mapping",
    rep("center: [0.0, 0.0, -4.0]", "center: {x: 0, y: 0, z: -4}"),
    "trajectory.center",
)
add("type-center-string", rep("center: [0.0, 0.0, -4.0]", "center: '0,0,-4'"), "trajectory.center")
add("type-vehicles-int", rep("vehicles:\n" + V1 + V2, "vehicles: 2\n"), "vehicles: expected")
add("type-vehicle-null", rep(V2, "  - null\n"), "vehicles[1]")
add(
    "type-gains-list",
    rep("gains: {k_x: 1.5, k_v: 2.0, k_q: 12.0, k_w: 7.0, k_Q: 25.0}", "gains: [1.5, 2.0]"),
    "controller.gains",
)
add("type-timestamp", rep("duration_s: 30.0", "duration_s: 2026-12-14"), "duration_s")
add("type-norway-action", rep("end: {action: hold}", "end: {action: no}"), "end.action")
add(
    "type-ground-start-string",
    rep("offset: [3.0, -2.0, 2.0]", "offset: [3.0, -2.0, 2.0]\n  ground_start: 'yes'"),
    "initial.ground_start",
)
add("type-seed-float", rep("seed: 0", "seed: 1.5"), "simulation.seed")
add("type-binary-tag", rep("duration_s: 30.0", "duration_s: !!binary AAAA"), "duration_s")
add("type-set-tag", rep("radius: 2.0 ", "radius: !!set {a, b} "), "trajectory.radius")
add("type-name-int", rep("name: paper-circle", "name: 12345"), "name")
# --- missing keys
add("missing-duration", rep("duration_s: 30.0\n", ""), "duration_s: missing required key")
add(
    "missing-trajectory",
    BASE[: BASE.index("trajectory:")] + BASE[BASE.index("duration_s:") :],
    "trajectory: missing required key",
)
add("missing-radius", rep("  radius: 2.0           # m, A\n", ""), "trajectory.radius: missing")
add(
    "missing-kind",
    rep("  kind: circle          # x_ld = c + [A sin(w t), A cos(w t), 0]\n", ""),
    "trajectory: missing required key 'kind'",
)
add(
    "missing-cable-length",
    rep("cable_length: 1.0, yaw: 0.0}\n  - {name: quad2", "yaw: 0.0}\n  - {name: quad2"),
    "vehicles[0].cable_length",
)
add(
    "missing-schedule",
    rep("schedule:\n  " + BETA + "  # rad, pi/4 each\n  gamma: 0.0\n", ""),
    "schedule: required",
)
add(
    "missing-inline-inertia",
    rep(
        "airframe: x500, cable_length: 1.0, yaw: 0.0}\n  - {name: quad2",
        "airframe: {mass: 1.5, arm_length: 0.25, motor: {thrust_max_n: 8.0}}, cable_length: 1.0}\n"
        "  - {name: quad2",
    ),
    "vehicles[0].airframe.inertia",
)
# --- unknown keys
add("unknown-top-key", BASE + "\nfaultz: {loss: 0.1}\n", "faultz: unknown key")
add(
    "unknown-nested-key",
    rep("max_tilt_deg: 60.0", "max_tilt_deg: 60.0\n  max_tlit: 3"),
    "safety.max_tlit: unknown key",
)
add("unknown-gain", rep("k_Q: 25.0}", "k_Q: 25.0, k_z: 1.0}"), "controller.gains.k_z: unknown key")
add(
    "unknown-vehicle-key",
    rep("yaw: 0.0}\n  - {name: quad2", "yaw: 0.0, mass: 3}\n  - {name: quad2"),
    "vehicles[0].mass: unknown key",
)
add("unknown-profile", rep("load: point-mass-500g", "load: point-mass-5t"), "no load profile")
add(
    "unknown-airframe-profile",
    rep("airframe: x500, cable", "airframe: x900, cable"),
    "vehicles[0].airframe: no airframe profile",
)
add(
    "unknown-trajectory-kind",
    rep("kind: circle ", "kind: square "),
    "trajectory.kind: expected one of",
)
add("unknown-controller-kind", rep("  kind: cooperative\n", "  kind: magic\n"), "controller.kind")
# --- numbers
add("num-nan-duration", rep("duration_s: 30.0", "duration_s: .nan"), "duration_s")
add("num-inf-radius", rep("radius: 2.0 ", "radius: .inf "), "trajectory.radius")
add(
    "num-neg-inf-center",
    rep("center: [0.0, 0.0, -4.0]", "center: [0.0, 0.0, -.inf]"),
    "trajectory.center[2]",
)
add("num-nan-beta", rep(BETA, "beta: [.nan, 0.7853981633974483]"), "schedule.beta[0]")
add("num-overflow-float", rep("radius: 2.0 ", "radius: 1e400 "), "trajectory.radius")
add("num-huge-float", rep("radius: 2.0 ", "radius: 1e300 "), "trajectory.radius")
add("num-huge-int", rep("seed: 0", "seed: 1" + "0" * 4000), "simulation.seed")
add(
    "num-huge-rate",
    rep("physics_rate_hz: 1000.0", "physics_rate_hz: 1.0e12"),
    "simulation.physics_rate_hz",
)
add("num-negative-load-mass", rep("load: point-mass-500g", "load: {mass: -0.5}"), "load.mass")
add("num-zero-load-mass", rep("load: point-mass-500g", "load: {mass: 0.0}"), "load.mass")
add(
    "num-negative-airframe-mass",
    rep("airframe: x500, cable", "airframe: {profile: x500, mass: -1.5}, cable"),
    "mass: expected greater than 0",
)
add(
    "num-zero-cable",
    rep(
        "cable_length: 1.0, yaw: 0.0}\n  - {name: quad2",
        "cable_length: 0, yaw: 0.0}\n  - {name: quad2",
    ),
    "vehicles[0].cable_length",
)
add("num-negative-duration", rep("duration_s: 30.0", "duration_s: -30.0"), "duration_s")
add(
    "num-zero-control-rate",
    rep("control_rate_hz: 100.0", "control_rate_hz: 0.0"),
    "simulation.control_rate_hz",
)
add("num-rates-not-multiple", rep("control_rate_hz: 100.0", "control_rate_hz: 300.0"), "simulation")
add("num-tilt-90", rep("max_tilt_deg: 60.0", "max_tilt_deg: 90.0"), "safety.max_tilt_deg")
add(
    "num-sysid-256",
    rep("abort: {action: land}", "abort: {action: land}\nbridge: {sysid_start: 256}"),
    "bridge.sysid_start",
)
add("num-negative-seed", rep("seed: 0", "seed: -1"), "simulation.seed")
add(
    "num-timeout-zero",
    rep("telemetry_timeout_s: 0.5", "telemetry_timeout_s: 0"),
    "monitor.telemetry_timeout_s",
)
# --- beta and structure
add("beta-above-half-pi", rep(BETA, "beta: [1.6, 0.7]"), "schedule.beta[0]")
add("beta-zero", rep(BETA, "beta: [0.7, 0.0]"), "schedule.beta[1]")
add("beta-negative", rep(BETA, "beta: [-0.7, 0.7]"), "schedule.beta[0]")
add("beta-count", rep(BETA, "beta: [0.7]"), "schedule.beta: expected 2 angles")
add("beta-expression", rep(BETA, "beta: [pi/4, pi/4]"), "schedule.beta[0]")
add("beta-thousand", rep(BETA, "beta: [" + ", ".join(["0.7"] * 1000) + "]"), "schedule.beta")
add("vehicles-empty", rep("vehicles:\n" + V1 + V2, "vehicles: []\n"), "vehicles")
add("vehicles-too-many", rep("vehicles:\n" + V1 + V2, "vehicles:\n" + V1 * 40), "vehicles")
add("short-vector", rep("offset: [3.0, -2.0, 2.0]", "offset: [3.0, -2.0]"), "initial.offset")
add(
    "long-vector",
    rep("offset: [3.0, -2.0, 2.0]", "offset: [3.0, -2.0, 2.0, 1.0]"),
    "initial.offset",
)
add(
    "geofence-inverted",
    rep("min: [-20.0, -20.0, -20.0]", "min: [30.0, -20.0, -20.0]"),
    "safety.geofence",
)
add(
    "motor-limits-inverted",
    rep("airframe: x500, cable", "airframe: {profile: x500, motor: {thrust_min_n: 9.0}}, cable"),
    "motor",
)
add("name-too-long", rep("name: paper-circle", "name: " + "n" * 5000), "name")
add("no-load-cooperative", rep("load: point-mass-500g", "load: null"), "load: required")
# --- YAML-level attacks
add(
    "yaml-billion-laughs",
    "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n"
    + "".join(
        f"{chr(98 + k)}: &{chr(98 + k)} [" + ", ".join([f"*{chr(97 + k)}"] * 9) + "]\n"
        for k in range(8)
    ),
    "aliases",
)
add("yaml-alias-merge", "base: &b {duration_s: 5.0}\nmission:\n  <<: *b\n", "aliases")
add("yaml-unknown-alias", rep("duration_s: 30.0", "duration_s: *nowhere"), "aliases")
add("yaml-unknown-anchor-only", rep("radius: 2.0 ", "radius: &r 2.0\n  rr: *r "), "aliases")
add(
    "yaml-python-object",
    BASE + "\nx: !!python/object/apply:os.system ['echo pwned']\n",
    "python/object",
)
add(
    "yaml-python-name",
    rep("duration_s: 30.0", "duration_s: !!python/name:os.system"),
    "python/name",
)
add("yaml-custom-tag", rep("duration_s: 30.0", "duration_s: !seconds 30"), "seconds")
add("yaml-deep-flow-lists", "a: " + "[" * 1500 + "]" * 1500 + "\n", "nesting")
add("yaml-deep-flow-maps", "a: " + "{a: " * 1500 + "1" + "}" * 1500 + "\n", "nesting")
add("yaml-deep-block", "".join(" " * k + "a:\n" for k in range(600)) + " " * 600 + "1\n", "nesting")
add("yaml-syntax-unclosed", rep("vehicles:", "vehicles: [\n"), "YAML error")
add("yaml-tabs", rep("  kind: cooperative\n", "\tkind: cooperative\n"), "YAML error")
add("yaml-duplicate-key", BASE + "\nduration_s: 5.0\n", "duplicate key 'duration_s'")
add(
    "yaml-duplicate-nested",
    rep("radius: 2.0 ", "radius: 2.0\n  radius: 3.0 "),
    "duplicate key 'radius'",
)
add("yaml-complex-key", "? [a, b]\n: 1\n", "unhashable key")
add("yaml-int-top-key", BASE + "\n1: one\n", "top-level keys must be strings")
add("yaml-two-documents", BASE + "\n---\nname: second\n", "another document")
add("yaml-huge-flow-list", "a: [" + ",".join(["1"] * 30_000) + "]\n", "YAML values")
add("yaml-many-keys", "".join(f"k{i}: {i}\n" for i in range(6_000)), "YAML values")
add(
    "name-path-traversal",
    rep("name: paper-circle", "name: ../../../tmp/evil"),
    "name: must be a plain",
)
add("name-absolute", rep("name: paper-circle", "name: /etc/cron.d/x"), "name: must be a plain")
add("name-dotdot", rep("name: paper-circle", "name: '..'"), "name: must be a plain")
add("name-escape", rep("name: paper-circle", 'name: "\\e]0;pwned\\a"'), "name: must be a plain")
add("yaml-bad-directive", "%YAML 2.0\n---\n" + BASE, "YAML")
add("yaml-top-list", "- 1\n- 2\n", "top level must be a mapping")
add("yaml-top-scalar", "just a string\n", "top level must be a mapping")
add("yaml-only-comments", "# nothing here\n# at all\n", "top level must be a mapping")
add("empty", "", "top level must be a mapping")
add("yaml-null-byte", b"name: a\x00b\n", "unacceptable character")  # NUL: not valid YAML text
add("yaml-control-char-key", BASE + '\n"\\e[31mred\\e[0m": 1\n', "unknown key")
add("yaml-newline-key", BASE + '\n"a\\nb": 1\n', "unknown key")
add("yaml-huge-key", BASE + "\n" + "k" * 2000 + ": 1\n", "YAML error")
add("yaml-long-key", BASE + "\n" + "k" * 1000 + ": 1\n", "unknown key")
add("yaml-surrogate", BASE + '\n"\\ud800": 1\n', "expected a valid string")
add("binary-garbage", bytes(range(256)) * 4, "hostile_missions")
add("non-utf8-latin1", ("# caf\xe9\n" + BASE).encode("latin-1"), "cannot read")
add("utf16", BASE.encode("utf-16"), "hostile_missions")
add(
    "path-traversal-profile",
    rep("load: point-mass-500g", "load: ../../etc/passwd"),
    "expected a profile name",
)
add(
    "profile-name-not-string",
    rep("load: point-mass-500g", "load: {profile: 5}"),
    "expected a profile name",
)

for name, (text, _) in cases.items():
    data = text.encode() if isinstance(text, str) else text
    (OUT / f"{name}.yaml").write_bytes(data)
lines = [f"{name}.yaml\t{expect}" for name, (_, expect) in sorted(cases.items())]
(OUT / "expected.tsv").write_text(
    "# file<TAB>substring its one-line error must contain\n" + "\n".join(lines) + "\n"
)
print(len(cases), "cases")
