#!/usr/bin/python3
"""Cross-builds the Cortex-M4F firmware, runs it under qemu-system-arm (-M mps2-an386,
semihosting, the instruction-counting plugin) and compares its final state with the host's float
build of the same loop (e2a_host_reference).

Tolerance: |q_firmware - q_host| <= 1e-5 (rad, m) per component, and the goal reached at the same
control instant (+-1). Both builds do the same IEEE-754 binary32 operations in the same order
(no FMA contraction on either side); they differ only in the last bits that newlib's and glibc's
sinf/cosf/atan2f return. Such perturbations are of the size of float rounding itself, so the two
must agree at least as well as float agrees with double, which the host reference measures
(about 2e-6 on E2A); 1e-5 is five times that. A real defect (a parameter, an equation, a
unit) moves the final posture by more than the stop precision delta = 0.02.

Writes BUILD/firmware-report.txt: sizes, instruction counts per control step and its trig floor.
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
REGIONS = ("step", "floor", "plant", "empty")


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


def symbol_addresses(nm, elf, names):
    table = {}
    for line in subprocess.run([nm, elf], check=True, text=True,
                               capture_output=True).stdout.splitlines():
        parts = line.split()
        if len(parts) == 3:
            table[parts[2]] = "0x" + parts[0]
    missing = [n for n in names if n not in table]
    if missing:
        sys.exit(f"FAIL: symbols missing from the firmware: {missing}")
    return {n: table[n] for n in names}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--host-reference", required=True)
    a = ap.parse_args()
    os.makedirs(a.build, exist_ok=True)
    toolchain = os.path.join(a.source, "cmake/toolchains/arm-none-eabi-cortex-m4f.cmake")

    # 1. Cross-build (incremental when the build directory exists).
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    run(["cmake", "-S", a.source, "-B", a.build, *generator,
         f"-DCMAKE_TOOLCHAIN_FILE={toolchain}", "-DCMAKE_BUILD_TYPE=Release"],
        stdout=subprocess.DEVNULL)
    run(["cmake", "--build", a.build])
    elf = os.path.join(a.build, "firmware", "ntrailer_firmware.elf")
    size = run(["arm-none-eabi-size", elf], capture_output=True).stdout
    print(size)
    text, data, bss = (int(x) for x in size.splitlines()[1].split()[:3])

    # 2. The plugin, with plain gcc.
    plugin = os.path.join(a.build, "libinsn_count.so")
    src = os.path.join(a.source, "firmware", "insn_count_plugin.c")
    if not os.path.exists(plugin) or os.path.getmtime(plugin) < os.path.getmtime(src):
        run(["gcc", "-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-o", plugin, src])

    # 3. Run under QEMU.
    marks = symbol_addresses("arm-none-eabi-nm", elf,
                             ["ntrailer_mark_end", "ntrailer_mark_end_idle"] +
                             [f"ntrailer_mark_{r}_begin" for r in REGIONS])
    counts_file = os.path.join(a.build, "insn-counts.txt")
    plugin_args = [f"out={counts_file}", f"end={marks['ntrailer_mark_end']}",
                   f"end_idle={marks['ntrailer_mark_end_idle']}"]
    plugin_args += [f"{r}={marks[f'ntrailer_mark_{r}_begin']}" for r in REGIONS]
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
        sys.exit(f"FAIL: firmware exit status {fw.returncode} (124 = timeout: a fault spins)")

    # 4. The host's float build of the same loop.
    host = run([a.host_reference], capture_output=True)
    print(host.stdout)

    f, h = parse(fw.stdout), parse(host.stdout)
    failures = []
    for key in ("valid", "library_match"):
        if f.get(key) != ["1"]:
            failures.append(f"firmware {key} = {f.get(key)}")
    if f.get("run_allocations") != ["0"]:
        failures.append(f"firmware allocated during the run: {f.get('run_allocations')}")
    if f.get("not_ok") != ["0"]:
        failures.append(f"firmware steps with invalid_input/numerical_failure: {f.get('not_ok')}")
    if f.get("instants") != h.get("instants"):
        failures.append(f"instants {f.get('instants')} vs host {h.get('instants')}")
    goal_f, goal_h = int(f["goal_instant"][0]), int(h["goal_instant"][0])
    if goal_f < 0 or abs(goal_f - goal_h) > 1:
        failures.append(f"goal reached at instant {goal_f}, host {goal_h}")

    q_f, q_h = floats_from_bits(f["q_bits"]), floats_from_bits(h["q_bits"])
    q_d = [float(x) for x in h["double_q_value"]]
    gap = max(abs(x - y) for x, y in zip(q_f, q_h))
    gap_double = max(abs(x - y) for x, y in zip(q_h, q_d))
    names = ["beta_1", "beta_2", "beta_3", "theta_N", "x_N", "y_N"]
    print("component   firmware          host float        host double       |fw - host|")
    for n, x, y, z in zip(names, q_f, q_h, q_d):
        print(f"{n:9s}  {x: .9e}  {y: .9e}  {z: .9e}  {abs(x - y):.2e}")
    print(f"max |firmware - host float| = {gap:.3e} (tolerance {TOLERANCE:g}); "
          f"max |host float - host double| = {gap_double:.3e}")
    if not gap <= TOLERANCE:
        failures.append(f"final state differs from the host float build by {gap:.3e} > {TOLERANCE}")

    # 5. Instruction counts.
    counts = {}
    with open(counts_file) as cf:
        for line in cf:
            m = re.match(r"(\S+) count=(\d+) mean=([\d.]+) min=(\d+) max=(\d+)", line)
            if m:
                counts[m.group(1)] = (int(m.group(2)), float(m.group(3)), int(m.group(4)),
                                      int(m.group(5)))
    for r in ("step", "floor", "empty"):
        if r not in counts or counts[r][0] == 0:
            failures.append(f"no instruction count for {r}")
    if not failures:
        overhead = counts["empty"][1]
        step = counts["step"][1] - overhead
        floor = counts["floor"][1] - overhead
        lines = [
            "Cortex-M4F firmware (qemu-system-arm -M mps2-an386), E2A, N = 3, float",
            f"flash (text + data) = {text + data} B ({(text + data) / 1024:.1f} KiB), "
            f"RAM (data + bss) = {data + bss} B, text {text}, data {data}, bss {bss}",
            f"instructions per control step (moving, {counts['step'][0]} steps): mean "
            f"{step:.0f}, min {counts['step'][2] - overhead:.0f}, max "
            f"{counts['step'][3] - overhead:.0f}",
        ]
        if "step_idle" in counts:
            lines.append(f"instructions per control step (goal reached, "
                         f"{counts['step_idle'][0]} steps): {counts['step_idle'][1] - overhead:.0f}")
        lines += [
            f"trig floor (4 sinf+cosf, atan2f, sqrtf) on the same inputs: mean {floor:.0f}",
            f"step / floor = {step / floor:.2f}",
            f"RK4 plant, one control period (10 substeps): mean "
            f"{counts['plant'][1] - overhead:.0f} instructions",
            f"marker overhead subtracted: {overhead:.0f} instructions",
        ]
        report = "\n".join(lines) + "\n"
        print(report)
        with open(os.path.join(a.build, "firmware-report.txt"), "w") as rf:
            rf.write(report)

    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
