#!/usr/bin/python3
"""Cross-builds the two Cortex-M4F firmware images, runs each under qemu-system-arm
(-M mps2-an386, semihosting, the instruction-counting plugin) and compares it with the host's
float build of the same loop (e2a_host_reference):

  e2a           ntrailer_firmware.elf, E2A (firmware/e2a_parking.hpp)
  joint-limits  ntrailer_firmware_joint_limits.elf, E2A with |beta_i| <= 0.6 rad inside the joint
                guard and its pull-up recovery (firmware/e2a_joint_limits.hpp)

Tolerance: |q_firmware - q_host| <= 1e-5 (rad, m) per component, and the goal reached at the same
control instant (+-1). Both builds do the same IEEE-754 binary32 operations in the same order
(no FMA contraction on either side); they differ only in the last bits that newlib's and glibc's
sinf/cosf/atan2f return. Such perturbations are of the size of float rounding itself, so the two
must agree at least as well as float agrees with double, which the host reference measures
(about 2e-6 on E2A); 1e-5 is five times that. A real defect (a parameter, an equation, a
unit) moves the final posture by more than the stop precision delta = 0.02. With the guard, the
guard's record must agree too: the same number of pull-ups and time-outs, the pull-up's start and
end instants and the instants spent in each mode within +-1, and every |beta_i| within its limit
on the firmware (the guard's promise).

Writes BUILD/firmware-report.txt: sizes, instruction counts per control step and its trig floor,
for both images.
"""
import argparse
import os
import re
import shutil
import struct
import subprocess
import sys

TOLERANCE = 1e-5
QEMU_TIMEOUT_S = 120
JOINT_LIMIT = 0.6  # scenarios/e2a-joint-limits.yaml
NAMES = ["beta_1", "beta_2", "beta_3", "theta_N", "x_N", "y_N"]
# Markers besides the regions' begin markers; the linker drops those an image never calls.
MARKS = ["end", "end_idle", "as_limited", "as_pull_up", "as_idle"]


def run(cmd, **kw):
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=True, text=True, **kw)


def parse(text):
    out = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) >= 2:
            out[parts[0]] = parts[1:]
    return out


def floats_from_bits(words):
    return [struct.unpack("<f", struct.pack("<I", int(w, 16)))[0] for w in words]


def symbol_addresses(nm, elf, names, optional=()):
    table = {}
    for line in subprocess.run([nm, elf], check=True, text=True,
                               capture_output=True).stdout.splitlines():
        parts = line.split()
        if len(parts) == 3:
            table[parts[2]] = "0x" + parts[0]
    missing = [n for n in names if n not in table]
    if missing:
        sys.exit(f"FAIL: symbols missing from the firmware: {missing}")
    return {n: table[n] for n in list(names) + list(optional) if n in table}


def sizes(elf):
    size = run(["arm-none-eabi-size", elf], capture_output=True).stdout
    print(size)
    text, data, bss = (int(x) for x in size.splitlines()[1].split()[:3])
    return {"text": text, "data": data, "bss": bss, "flash": text + data, "ram": data + bss}


def run_qemu(elf, plugin, regions, counts_file):
    """Runs one image; returns its stdout and the plugin's counts {region: (n, mean, min, max)}."""
    marks = symbol_addresses("arm-none-eabi-nm", elf,
                             ["ntrailer_mark_end"] + [f"ntrailer_mark_{r}_begin" for r in regions],
                             [f"ntrailer_mark_{m}" for m in MARKS])
    plugin_args = [f"out={counts_file}"] + [f"{m}={marks[f'ntrailer_mark_{m}']}" for m in MARKS
                                          if f"ntrailer_mark_{m}" in marks]
    plugin_args += [f"{r}={marks[f'ntrailer_mark_{r}_begin']}" for r in regions]
    try:
        fw = subprocess.run(
            ["timeout", str(QEMU_TIMEOUT_S), "qemu-system-arm", "-M", "mps2-an386", "-nographic",
             "-semihosting", "-monitor", "none", "-serial", "none", "-kernel", elf,
             "-plugin", plugin + "," + ",".join(plugin_args)],
            text=True, capture_output=True, timeout=QEMU_TIMEOUT_S + 10)
    except subprocess.TimeoutExpired:
        sys.exit("FAIL: qemu did not finish")
    print(fw.stdout)
    if fw.returncode != 0:
        print(fw.stderr)
        sys.exit(f"FAIL: {os.path.basename(elf)} exit status {fw.returncode} "
                 "(124 = timeout: a fault spins)")
    counts = {}
    with open(counts_file) as cf:
        for line in cf:
            m = re.match(r"(\S+) count=(\d+) mean=([\d.]+) min=(\d+) max=(\d+)", line)
            if m:
                counts[m.group(1)] = (int(m.group(2)), float(m.group(3)), int(m.group(4)),
                                      int(m.group(5)))
    return fw.stdout, counts


def compare_runs(f, h, failures, label):
    """The checks both images share; returns the largest |q_firmware - q_host|."""
    for key in ("valid", "library_match"):
        if f.get(key) != ["1"]:
            failures.append(f"{label}: firmware {key} = {f.get(key)}")
    if h.get("scenario_file_match") != ["1"]:
        failures.append(f"{label}: the firmware's constants differ from the scenario file")
    if f.get("run_allocations") != ["0"]:
        failures.append(f"{label}: firmware allocated during the run: {f.get('run_allocations')}")
    if f.get("not_ok") != ["0"]:
        failures.append(f"{label}: steps with invalid_input/numerical_failure: {f.get('not_ok')}")
    if f.get("instants") != h.get("instants"):
        failures.append(f"{label}: instants {f.get('instants')} vs host {h.get('instants')}")
    goal_f, goal_h = int(f["goal_instant"][0]), int(h["goal_instant"][0])
    if goal_f < 0 or abs(goal_f - goal_h) > 1:
        failures.append(f"{label}: goal reached at instant {goal_f}, host {goal_h}")

    q_f, q_h = floats_from_bits(f["q_bits"]), floats_from_bits(h["q_bits"])
    q_d = [float(x) for x in h["double_q_value"]]
    gap = max(abs(x - y) for x, y in zip(q_f, q_h))
    gap_double = max(abs(x - y) for x, y in zip(q_h, q_d))
    print(f"{label}: component   firmware          host float        host double       "
          "|fw - host|")
    for n, x, y, z in zip(NAMES, q_f, q_h, q_d):
        print(f"{n:9s}  {x: .9e}  {y: .9e}  {z: .9e}  {abs(x - y):.2e}")
    print(f"{label}: max |firmware - host float| = {gap:.3e} (tolerance {TOLERANCE:g}); "
          f"max |host float - host double| = {gap_double:.3e}")
    if not gap <= TOLERANCE:
        failures.append(f"{label}: final state differs from the host float build by {gap:.3e} > "
                        f"{TOLERANCE}")
    return gap, gap_double


def compare_guard(f, h, failures):
    label = "joint-limits"
    for key in ("pull_ups", "timeouts"):
        if f.get(key) != h.get(key):
            failures.append(f"{label}: {key} {f.get(key)} vs host {h.get(key)}")
    if f.get("pull_ups") == ["0"]:
        failures.append(f"{label}: no pull-up: the run no longer exercises the recovery")
    for key in ("first_pull_up", "resumed"):
        if abs(int(f[key][0]) - int(h[key][0])) > 1:
            failures.append(f"{label}: {key} at instant {f[key][0]}, host {h[key][0]}")
    for mode, x, y in zip(("task", "guarded", "pull_up", "resumed"), f["mode_instants"],
                          h["mode_instants"]):
        if abs(int(x) - int(y)) > 1:
            failures.append(f"{label}: {x} instants in mode {mode}, host {y}")
    if f.get("within_limits") != ["1"]:
        failures.append(f"{label}: a joint left its limit on the firmware")
    beta_f = floats_from_bits(f["max_abs_beta_bits"])
    if not all(b <= JOINT_LIMIT for b in beta_f):
        failures.append(f"{label}: max |beta_i| = {beta_f} beyond {JOINT_LIMIT}")
    print(f"{label}: max |beta_i| firmware {['%.6f' % b for b in beta_f]}, host float "
          f"{['%.6f' % b for b in floats_from_bits(h['max_abs_beta_bits'])]}, host double "
          f"{['%.6f' % float(b) for b in h['double_max_abs_beta_value']]} (limit {JOINT_LIMIT})")


def net(counts, region, overhead):
    """(brackets, mean, min, max) of a region's brackets less the markers' own instructions."""
    n, mean, lo, hi = counts[region]
    return n, mean - overhead, lo - overhead, hi - overhead


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--host-reference", required=True)
    a = ap.parse_args()
    os.makedirs(a.build, exist_ok=True)
    toolchain = os.path.join(a.source, "cmake/toolchains/arm-none-eabi-cortex-m4f.cmake")

    # 1. Cross-build both images (incremental when the build directory exists).
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    run(["cmake", "-S", a.source, "-B", a.build, *generator,
         f"-DCMAKE_TOOLCHAIN_FILE={toolchain}", "-DCMAKE_BUILD_TYPE=Release"],
        stdout=subprocess.DEVNULL)
    run(["cmake", "--build", a.build])
    elf = os.path.join(a.build, "firmware", "ntrailer_firmware.elf")
    elf_guard = os.path.join(a.build, "firmware", "ntrailer_firmware_joint_limits.elf")
    size, size_guard = sizes(elf), sizes(elf_guard)

    # 2. The plugin, with plain gcc.
    plugin = os.path.join(a.build, "libinsn_count.so")
    src = os.path.join(a.source, "firmware", "insn_count_plugin.c")
    if not os.path.exists(plugin) or os.path.getmtime(plugin) < os.path.getmtime(src):
        run(["gcc", "-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-o", plugin, src])

    # 3. Each image under QEMU, and the host's float build of its loop.
    failures = []
    out, counts = run_qemu(elf, plugin, ("step", "floor", "plant", "empty"),
                           os.path.join(a.build, "insn-counts.txt"))
    host = run([a.host_reference], capture_output=True)
    print(host.stdout)
    f_p = parse(out)
    gap, gap_double = compare_runs(f_p, parse(host.stdout), failures, "e2a")

    out_g, counts_g = run_qemu(elf_guard, plugin, ("step", "plain", "floor", "plant", "empty"),
                               os.path.join(a.build, "insn-counts-joint-limits.txt"))
    host_g = run([a.host_reference, "joint-limits"], capture_output=True)
    print(host_g.stdout)
    f_g, h_g = parse(out_g), parse(host_g.stdout)
    gap_g, gap_double_g = compare_runs(f_g, h_g, failures, "joint-limits")
    compare_guard(f_g, h_g, failures)

    # 4. Instruction counts.
    for label, c, regions in (("e2a", counts, ("step", "floor", "empty")),
                              ("joint-limits", counts_g,
                               ("step", "plain", "step_pull_up", "floor", "empty"))):
        for r in regions:
            if r not in c or c[r][0] == 0:
                failures.append(f"{label}: no instruction count for {r}")
    if not failures:
        lines = report_plain(size, counts, f_p, gap, gap_double)
        lines += [""] + report_guarded(size, size_guard, counts, counts_g, f_p, f_g, gap_g,
                                       gap_double_g)
        report = "\n".join(lines) + "\n"
        print(report)
        with open(os.path.join(a.build, "firmware-report.txt"), "w") as rf:
            rf.write(report)

    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        return 1
    print("PASS")
    return 0


def size_line(s, f):
    stack = int(f["stack_used"][0])
    return (f"flash (text + data) = {s['flash']} B ({s['flash'] / 1024:.1f} KiB), "
            f"RAM (data + bss) = {s['ram']} B (text {s['text']}, data {s['data']}, bss "
            f"{s['bss']}) + stack high-water {stack} B = {s['ram'] + stack} B")


def report_plain(size, counts, f, gap, gap_double):
    o = counts["empty"][1]
    n, step, lo, hi = net(counts, "step", o)
    floor = net(counts, "floor", o)[1]
    lines = [
        "Image 1: ntrailer_firmware.elf, E2A, N = 3, float (qemu-system-arm -M mps2-an386)",
        size_line(size, f),
        f"instructions per control step (moving, {n} steps): mean {step:.0f}, min {lo:.0f}, "
        f"max {hi:.0f}",
    ]
    if "step_idle" in counts:
        lines.append(f"instructions per control step (goal reached, {counts['step_idle'][0]} "
                     f"steps): {net(counts, 'step_idle', o)[1]:.0f}")
    lines += [
        f"trig floor (4 sinf+cosf, atan2f, sqrtf) on the same inputs: mean {floor:.0f}",
        f"step / floor = {step / floor:.2f}",
        f"RK4 plant, one control period (10 substeps): mean {net(counts, 'plant', o)[1]:.0f} "
        "instructions",
        f"final state vs host float build: max |difference| {gap:.2e} "
        f"(host float vs host double {gap_double:.2e})",
        f"marker overhead subtracted: {o:.0f} instructions",
    ]
    return lines


def report_guarded(size, size_guard, counts, counts_g, f_plain, f, gap, gap_double):
    o = counts_g["empty"][1]
    n, step, lo, hi = net(counts_g, "step", o)
    plain = net(counts_g, "plain", o)[1]
    floor = net(counts_g, "floor", o)[1]
    plain_image = net(counts, "step", counts["empty"][1])[1]
    modes = f["mode_instants"]
    lines = [
        "Image 2: ntrailer_firmware_joint_limits.elf, E2A with |beta_i| <= 0.6 rad, joint guard "
        "and pull-up recovery, N = 3, float",
        size_line(size_guard, f),
        f"  vs image 1: flash +{size_guard['flash'] - size['flash']} B, RAM "
        f"+{size_guard['ram'] - size['ram']} B, stack "
        f"+{int(f['stack_used'][0]) - int(f_plain['stack_used'][0])} B",
        f"run: {f['instants'][0]} instants, {f['pull_ups'][0]} pull-up (instants "
        f"{f['first_pull_up'][0]}-{f['resumed'][0]}), goal reached at instant "
        f"{f['goal_instant'][0]}; instants per mode task {modes[0]}, guarded {modes[1]}, "
        f"pull_up {modes[2]}, resumed {modes[3]}",
        f"guarded step, limits far (the cheap test skips the bound; {n} moving steps): mean "
        f"{step:.0f}, min {lo:.0f}, max {hi:.0f}",
        f"plain cascade step on the same inputs: mean {plain:.0f} "
        f"(image 1's step: {plain_image:.0f})",
        f"guarded / plain step, limits far = {step / plain:.2f}",
        f"trig floor on the same inputs: mean {floor:.0f}; guarded step / floor = "
        f"{step / floor:.2f}, plain step / floor = {plain / floor:.2f}",
    ]
    if "step_limited" in counts_g:
        k = net(counts_g, "step_limited", o)
        lines.append(f"guarded step evaluating the bound in full (a joint near its limit, "
                     f"{k[0]} steps): mean {k[1]:.0f}, max {k[3]:.0f}")
    p = net(counts_g, "step_pull_up", o)
    lines.append(f"pull-up steps ({p[0]}): mean {p[1]:.0f}, min {p[2]:.0f}, max {p[3]:.0f} (the "
                 "max is a step with a release rollout: up to 60 s of the guarded VFO on the "
                 "model, every 0.5 s)")
    if "step_idle" in counts_g:
        lines.append(f"guarded step at the goal ({counts_g['step_idle'][0]} steps): "
                     f"{net(counts_g, 'step_idle', o)[1]:.0f}")
    lines += [
        f"RK4 plant, one control period (10 substeps): mean {net(counts_g, 'plant', o)[1]:.0f} "
        "instructions",
        f"final state vs host float build: max |difference| {gap:.2e} "
        f"(host float vs host double {gap_double:.2e})",
    ]
    return lines


if __name__ == "__main__":
    sys.exit(main())
