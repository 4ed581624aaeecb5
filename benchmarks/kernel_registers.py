#!/usr/bin/env python
"""Registers per thread of warpplate's CUDA kernels, compiled for a given architecture on any machine.

Warp's NVRTC compiles CUDA without a GPU or a driver, so this runs a few tiny scenes on the CPU (which
instantiates the generic kernels for float32 and float64), compiles every kernel module ahead of time for
``--arch`` (default 90: H100 / H200) and reads the register count of each kernel from the cubin (the
EIATTR_REGCOUNT attribute of its .nv.info section) and its stack frame, the local memory a thread uses for
spilled registers and for arrays indexed at run time (EIATTR_FRAME_SIZE; printed after a slash where it is not
zero: local memory is cached device memory, far slower than a register). Registers bound the occupancy: an SM has 65536, so a kernel
of R registers keeps at most 65536 / (32 R) warps of 64 resident (R <= 32: all; 64: half; 128: a quarter),
and with few warps a latency-bound kernel cannot hide its memory and arithmetic latency.

    python benchmarks/kernel_registers.py            # sm_90
    python benchmarks/kernel_registers.py --arch 80  # A100
    python benchmarks/kernel_registers.py --spills   # and the bytes spilled, from ``ptxas -v`` (on the PATH)

``--spills`` assembles the same kernels' PTX with the CUDA toolkit's ``ptxas -v`` and prints the spill stores
of every kernel that spills, and for the one-block kernels the barriers their PTX has and its non-coherent loads
(ld.global.nc: none may read what the block writes) (a ptxas older than Warp's NVRTC gets the PTX with its ``.version`` lowered to
the newest one it accepts).
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import os
import re
import struct
import subprocess
import sys
import tempfile

EIATTR_REGCOUNT = 0x2F
EIATTR_FRAME_SIZE = 0x11
EIFMT_SVAL = 0x04
# the builds of the march (``elastodynamics.march_kernel``): nodes loaded ahead (Solver.interior_ahead), a register
# cap (Solver.interior_registers; 0: none), rows ahead fetched into L2 (Solver.interior_prefetch; 0: none)
MARCH_BUILDS = ((1, 0, 0), (2, 0, 0), (3, 0, 0), (3, 64, 0), (2, 80, 0), (1, 0, 4), (2, 0, 4))


def cubin_registers(path: str) -> dict[str, tuple[int, int]]:
    """{kernel symbol: (registers, stack frame bytes a thread)} from an ELF cubin."""
    b = open(path, "rb").read()
    shoff = struct.unpack_from("<Q", b, 0x28)[0]
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", b, 0x3A)
    secs = [struct.unpack_from("<IIQQQQIIQQ", b, shoff + k * shentsize) for k in range(shnum)]
    names_at = secs[shstrndx][4]

    def cstr(base, off):
        end = b.index(b"\0", base + off)
        return b[base + off:end].decode()

    symtab = next(s for s in secs if s[1] == 2)  # SHT_SYMTAB
    strtab = secs[symtab[6]][4]
    symbols = [cstr(strtab, struct.unpack_from("<I", b, symtab[4] + 24 * k)[0]) for k in range(symtab[5] // 24)]
    regs = {}
    for s in secs:
        if not cstr(names_at, s[0]).startswith(".nv.info"):
            continue
        p, end = s[4], s[4] + s[5]
        while p < end:
            fmt, attr = b[p], b[p + 1]
            if fmt == EIFMT_SVAL:
                size = struct.unpack_from("<H", b, p + 2)[0]
                if attr in (EIATTR_REGCOUNT, EIATTR_FRAME_SIZE):
                    index, count = struct.unpack_from("<II", b, p + 4)
                    at = 0 if attr == EIATTR_REGCOUNT else 1
                    regs[symbols[index]] = tuple(count if k == at else v
                                                 for k, v in enumerate(regs.get(symbols[index], (0, 0))))
                p += 4 + size
            elif fmt in (0x02, 0x03):  # EIFMT_HVAL, EIFMT_BVAL with a 2-byte value
                p += 4
            else:
                p += 2
    return regs


def ptxas_spills(path: str, arch: int) -> dict[str, int]:
    """{kernel symbol: bytes of spill stores} of a PTX file, from ``ptxas -v``."""
    text = open(path, "rb").read().replace(b"\0", b"").decode()
    versions = [None, "9.0"] + [f"8.{k}" for k in range(8, -1, -1)]  # as written, then lower until accepted
    for version in versions:
        src = text if version is None else re.sub(r"\.version \d+\.\d+", f".version {version}", text, count=1)
        with tempfile.NamedTemporaryFile("w", suffix=".ptx", delete=False) as f:
            f.write(src)
        r = subprocess.run(["ptxas", f"-arch=sm_{arch}", "-v", f.name, "-o", os.devnull], capture_output=True,
                           text=True)
        os.unlink(f.name)
        if r.returncode == 0:
            spills, name = {}, None
            for line in r.stderr.splitlines():
                m = re.search(r"Compiling entry function '(\w+)'", line)
                if m:
                    name = m.group(1)
                m = re.search(r"(\d+) bytes spill stores", line)
                if m and name is not None:
                    spills[name] = int(m.group(1))
            return spills
    raise RuntimeError(f"ptxas could not assemble {path}: {r.stderr.strip()[:300]}")


def instantiate() -> None:
    """Run tiny scenes on the CPU in float32 and float64 so that every generic kernel has its overloads."""
    import warp as wp

    from warpplate.scenes import lamb_problem, paper_case
    from warpplate.solver import Solver

    for precision, face_solve in itertools.product(("float32", "float64"), ("direct", "sweeps")):
        for case, bottom in (("sphere", "free"), ("wedge", "clamped")):
            p = paper_case(case, bottom, cells_per_h=10, t_end=0.3, precision=precision, device="cpu")
            s = Solver(dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, face_solve=face_solve)))
            s.log_energy = True
            for _ in range(3):
                s.step()
            s.stress()
            s.face_profiles()
            # these faces are narrow (their body force inside the solve's block): the wide faces' kernel too
            wp.launch(s._k_surf.face_body_force, dim=(s.free_faces, s.grid.nx), device=s.device,
                      inputs=[s.state.u, s.state.w, s._stencil, s._flags[1], s._body, s._ctl, s._slot])
        p = lamb_problem(cells_per_h=10, precision=precision, device="cpu")
        s = Solver(dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, face_solve=face_solve)))
        for _ in range(3):
            s.step()
        s.interior_pairs = False  # (one column a thread: the float32 default on the CPU is two)
        for ahead, cap, prefetch in MARCH_BUILDS:  # each build of the march (Solver.interior_ahead,
            s.interior_ahead, s.interior_registers, s.interior_prefetch = ahead, cap, prefetch  # registers, prefetch)
            s.advance_interior()
        s.interior_ahead = s.interior_registers = s.interior_prefetch = None

    for precision in ("float32", "float64"):
        # the search of a top face whose tail is condensed (from 32 tail nodes, the whole grid from the start),
        # each solve, the direct one also on a held head (a block of 256 cooperative CPU threads, as on CUDA,
        # which makes the direct solve's kernels for held faces)
        # (and with a half and a quarter of the threads the whole grid's faces need: two and four equations a
        # thread, Solver.held = 2 and 4; and a quarter of those a condensed tail's head needs, four a thread)
        for face_solve, threads, tail in (("direct", 1, 32), ("sweeps", 1, 32), ("direct", 256, 32),
                                          ("direct", 256, None), ("direct", "/2", None), ("direct", "/4", None),
                                          ("direct", "head/4", 32)):
            p = paper_case("sphere", "clamped", cells_per_h=20, t_end=3.0, precision=precision, device="cpu")
            s = Solver(dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, face_solve=face_solve)))
            s.condense_tail_from, s.use_active_region = tail, False
            if threads in ("/2", "/4"):  # (equations a thread)
                threads = -(-s.free_faces * (s.grid.nx - 1) // int(threads[1]))
            elif threads == "head/4":  # (the search of a head four a thread, which Solver.held no longer
                threads = -(-s.contact._head // 4)  # takes: built here for its registers)
                s.held = lambda tail=None, s=s: 4 if tail is not None else Solver.held(s, tail)
            blocks, wp.config.enable_cpu_blocks = wp.config.enable_cpu_blocks, threads > 1
            s._face_threads = threads
            for _ in range(2):
                s.step()
            s.solve_surfaces(s.state.u, s.state.w)
            s.sync()
            wp.config.enable_cpu_blocks = blocks
            assert bool(s.held(s.contact.tail())) == (threads > 1) and (s.contact.tail() is None) == (tail is None)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--arch", type=int, default=90, help="CUDA compute capability x 10 (default 90)")
    ap.add_argument("--spills", action="store_true", help="also the spill stores from ptxas -v (needs ptxas)")
    args = ap.parse_args(argv)
    if args.spills and subprocess.run(["which", "ptxas"], capture_output=True).returncode != 0:
        print("error: --spills needs the CUDA toolkit's ptxas on the PATH", file=sys.stderr)
        return 2
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    import warp as wp

    wp.config.quiet = True
    instantiate()
    from warpplate.kernels import contact, control, diagnostics, elastodynamics, surfaces

    print(f"warp {wp.__version__}, sm_{args.arch}; registers per thread (occupancy bound: 65536 / (32 R) warps "
          "of 64 per SM) / bytes of stack frame a thread where not 0 (spills and run-time indexed arrays)")
    print(f"{'module':<15} {'kernel':<24} {'float32':>8} {'float64':>8}")
    units = [(m.__name__.rsplit(".", 1)[1], m, lambda name, m=m: getattr(m, name), "")
             for m in (elastodynamics, surfaces, control, diagnostics, contact)]  # (and the search: its factory's)
    for short, factory in (("surfaces", surfaces.solve_faces_kernel), ("contact", contact.search_contact_kernel)):
        for direct, held in ((True, 1), (True, 2), (True, 4), (True, 0), (False, 0)):  # the one-block kernels,
            k = factory(direct, held=held)  # built for each face solve in a module of their own
            label = {1: " (held)", 2: " (paired)", 4: " (quad)", 0: " (direct)" if direct else " (sweeps)"}[held]
            units.append((short, k.module, lambda name, k=k: k, label))
            if short == "contact":  # and the search for a condensed tail
                k = factory(direct, held=held, condensed=True)
                units.append((short, k.module, lambda name, k=k: k, label[:-1] + ", tail)"))
    for ahead, cap, prefetch in MARCH_BUILDS:
        k = elastodynamics.march_kernel(ahead, cap, prefetch)
        units.append(("elastodynamics", k.module, lambda name, k=k: k,
                      f" (+{ahead}" + (f" p{prefetch}" if prefetch else "") + (f" <= {cap})" if cap else ")")))
    for precision, prefetch in (("float32", 4), ("float64", 4), ("float32", 0)):  # two columns a thread: one
        k = elastodynamics.march_pairs_kernel(precision, prefetch)  # module a precision (a non-generic kernel)
        units.append(("elastodynamics", k.module, lambda name, k=k: k, f" (pairs {precision} p{prefetch})"))
    for short, module, kernel_named, suffix in units:
        try:
            paths = wp.compile_aot_module(module, arch=args.arch, use_ptx=False)
        except RuntimeError as err:  # (a kernel the scenes above did not instantiate: say so, go on)
            print(f"{short:<15} {suffix.strip():<24} not instantiated ({str(err)[:60]})")
            continue
        regs, spills = {}, {}
        for path in paths:
            regs.update(cubin_registers(str(path)))
        barriers = nc_loads = 0
        if args.spills:
            for path in wp.compile_aot_module(module, arch=args.arch, use_ptx=True):
                spills.update(ptxas_spills(str(path), args.arch))
                ptx = open(path, "rb").read().decode(errors="ignore")
                barriers += len(re.findall(r"\b(?:bar|barrier)\.sync", ptx))
                nc_loads += len(re.findall(r"ld\.global\.nc", ptx))
        kernels = {}
        for symbol, count in regs.items():
            if "_cuda_kernel" not in symbol:  # (the compiler's own functions: the slow paths of a division)
                continue
            name = symbol.split("_cuda_kernel")[0].rsplit("_", 1)[0]
            kernels.setdefault(name, {})[symbol] = count
        for name, overloads in sorted(kernels.items()):
            k = kernel_named(name)
            label = name.rsplit("_locals_", 1)[-1].strip("_") + suffix
            by_type = {}
            for key, ovl in k.overloads.items():
                types = {str(getattr(a.type, "dtype", a.type)) for a in ovl.adj.args}
                mangled = next((s for s in overloads if ovl.get_mangled_name() in s), None)
                if mangled is not None:  # the field precision: float32 if any argument is float32
                    by_type["float32" if any("float32" in t for t in types) else "float64"] = mangled
            if not k.overloads:  # a kernel without generic arguments
                by_type = {"float32": next(iter(overloads)), "float64": next(iter(overloads))}
            cells = []
            for prec in ("float32", "float64"):
                symbol = by_type.get(prec)
                cell = "-"
                if symbol is not None:
                    count, frame = overloads[symbol]
                    cell = f"{count}/{frame}" if frame else str(count)
                if symbol is not None and spills.get(symbol, 0) > 0:
                    cell += f" ({spills[symbol]} B spilled)"
                cells.append(cell)
            print(f"{short:<15} {label:<24} {cells[0]:>8} {cells[1]:>8}")
        if args.spills and suffix and short != "elastodynamics":  # a one-block kernel: its barriers, and no stale (non-coherent) loads
            print(f"{'':<15} {'':<24} PTX of both precisions: {barriers} barriers (bar.sync), {nc_loads} "
                  "non-coherent global loads (ld.global.nc)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
