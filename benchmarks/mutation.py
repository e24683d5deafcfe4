"""Mutation testing of the safety-critical modules with cosmic-ray (issue 15 point 5).

    python benchmarks/mutation.py obstacles                     # init, filter, exec, report
    python benchmarks/mutation.py obstacles --rerun-survivors   # after adding tests (and resume)
    python benchmarks/mutation.py obstacles --report            # the table row again

One session per module, configured by ``benchmarks/mutation/<module>.toml`` (the module's
path, the tests that exercise it, the timeout, optionally a ``[scope]`` of functions). The
source and tests are copied to a scratch folder first (``--workdir``, default
``/tmp/auvfleet-mutation/<module>``), because cosmic-ray mutates the file on disk for each
mutant; the checkout is never touched. A module with numba kernels is tested with
``NUMBA_DISABLE_JIT=1``, so that the mutated Python is what runs, not a cached kernel; one
without runs with the JIT on and a session-wide ``NUMBA_CACHE_DIR`` (a kernel's cache entry
is keyed on its own source file, never the mutated one). The test command goes through a
warm runner (see ``serve``) unless ``--cold``.

The operators are one mutant per site, as mutmut makes them (``+`` -> ``-``, ``<`` -> ``<=``,
...), plus the reversed comparisons (``<`` -> ``>``), which is what a margin check written
the wrong way round looks like. Excluded: the other operator permutations (``+`` -> ``<<``
and the like, each a near-duplicate of the first), ``RemoveDecorator`` (removing ``njit``
with the JIT off changes nothing) and the variable replacer / inserter (random).

Mutants shown to be equivalent are listed by name, with the reason, in
``benchmarks/mutation/equivalent.toml`` and left out of the score:
score = killed / (mutants - equivalent). A timeout counts as killed, and is reported apart.
"""

from __future__ import annotations

import argparse
import ast
import importlib
import json
import os
import re
import shlex
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import time
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CONFIGS = REPO / "benchmarks" / "mutation"


def split_test_command(command: str) -> tuple[dict[str, str], list[str]]:
    """``env VAR=value ... python -m pytest ARGS`` -> ({VAR: value}, ARGS)."""
    words = shlex.split(command)
    env = {}
    if words[0] == "env":
        words.pop(0)
        while "=" in words[0]:
            name, _, value = words.pop(0).partition("=")
            env[name] = value
    if words[:3] != ["python", "-m", "pytest"]:
        raise SystemExit(f"the test command must be [env ...] python -m pytest ...: {command}")
    return env, words[3:]


KEPT_OPERATORS = (
    "ReplaceBinaryOperator_(Add_Sub|Sub_Add|Mul_Div|Div_Mul|FloorDiv_Div|Mod_FloorDiv|Pow_Mul"
    "|BitAnd_BitOr|BitOr_BitAnd|BitXor_BitAnd|LShift_RShift|RShift_LShift)",
    "ReplaceComparisonOperator_(Lt_LtE|LtE_Lt|Gt_GtE|GtE_Gt|Lt_Gt|Gt_Lt|LtE_GtE|GtE_LtE"
    "|Eq_NotEq|NotEq_Eq|Is_IsNot|IsNot_Is)",
    "ReplaceUnaryOperator_(USub_UAdd|Delete_Not|Delete_Invert)",
    "AddNot",
    "ReplaceTrueWithFalse",
    "ReplaceFalseWithTrue",
    "ReplaceAndWithOr",
    "ReplaceOrWithAnd",
    "ReplaceBreakWithContinue",
    "ReplaceContinueWithBreak",
    "NumberReplacer",
    "ZeroIterationForLoop",
    "ExceptionReplacer",
)
# cr-filter-operators skips every operator that one of these patterns matches (re.match).
EXCLUDE_PATTERN = "core/(?!(" + "|".join(KEPT_OPERATORS) + ")$)"


def mutant_name(item) -> str:
    """``<file>:<line>:<operator>#<occurrence>`` — stable while the source is unchanged."""
    (mutation,) = item.mutations
    operator = mutation.operator_name.removeprefix("core/")
    line = mutation.start_pos[0]
    return f"{mutation.module_path.name}:{line}:{operator}#{mutation.occurrence}"


def run(cmd: list[str], cwd: Path) -> None:
    print("$", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=cwd, check=True)


def prepare(module: str, workdir: Path, warm: bool) -> Path:
    """Copy src/ and tests/ to ``workdir`` and write the full cosmic-ray config there."""
    # Keep the numba cache of an earlier session: its kernels are keyed on the source files'
    # paths and stamps, which the copies below keep (copy2), so only changed files recompile.
    cache, kept = workdir / "numba-cache", workdir.parent / f".{workdir.name}-numba-cache"
    if cache.exists():
        shutil.rmtree(kept, ignore_errors=True)
        cache.rename(kept)
    if workdir.exists():
        shutil.rmtree(workdir)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc")
    for folder in ("src", "tests"):
        shutil.copytree(REPO / folder, workdir / folder, ignore=ignore)
    shutil.copy2(REPO / "pyproject.toml", workdir / "pyproject.toml")
    if kept.exists():
        kept.rename(cache)
    return write_config(module, workdir, warm)


def write_config(module: str, workdir: Path, warm: bool) -> Path:
    """The module's config with the operator filter, its test command through the warm
    runner unless ``warm`` is False, as ``workdir/cosmic-ray.toml``."""
    config = (CONFIGS / f"{module}.toml").read_text()
    config += (
        "\n[cosmic-ray.filters.operators-filter]\n"
        f"exclude-operators = [{json.dumps(EXCLUDE_PATTERN)}]\n"
    )
    if warm:
        # The client is a copy: editing this script during a run cannot break it.
        shutil.copy2(__file__, workdir / "mutation_runner.py")
        client = f"{sys.executable} {workdir / 'mutation_runner.py'} --client {workdir / SOCKET} "
        settings = tomllib.loads(config)["cosmic-ray"]
        env, pytest_args = split_test_command(settings["test-command"])
        warm_command = client + shlex.join(pytest_args)
        config = config.replace(json.dumps(settings["test-command"]), json.dumps(warm_command))
        (workdir / "warm-env.json").write_text(json.dumps(env))
        if warm_command not in config:
            raise SystemExit("write the test command as one basic TOML string")
    path = workdir / "cosmic-ray.toml"
    path.write_text(config)
    return path


def warm_jit_cache(module: str, workdir: Path) -> None:
    """Compile the config's ``[jit-cache] modules`` into the session's ``NUMBA_CACHE_DIR``
    with the JIT on, for a session that runs with ``NUMBA_DISABLE_JIT=1``: an eagerly
    compiled ``@numba.vectorize`` (mission/prediction/risk.py) cannot be built with the JIT
    off, but loads from the cache. Its entry is keyed on its own file, which is not mutated."""
    config = tomllib.loads((CONFIGS / f"{module}.toml").read_text())
    modules = config.get("jit-cache", {}).get("modules", [])
    if not modules:
        return
    env, _ = split_test_command(config["cosmic-ray"]["test-command"])
    if "NUMBA_CACHE_DIR" not in env:
        raise SystemExit("[jit-cache] needs NUMBA_CACHE_DIR in the test command's environment")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_DISABLE_JIT"} | {
        "PYTHONPATH": str(workdir / "src"),
        "NUMBA_CACHE_DIR": str(workdir / env["NUMBA_CACHE_DIR"]),
    }
    code = "".join(f"import {name}\n" for name in modules)
    subprocess.run([sys.executable, "-c", code], cwd=workdir, env=env, check=True)


# The warm runner. Importing numpy, scipy and numba takes seconds on a loaded machine, longer
# than a module's tests; the server imports them once (every module the tests' collection
# imports, except auvfleet and the tests themselves) and forks a child per test command, which
# imports auvfleet afresh from the mutated copy and runs pytest.main.
SOCKET = "pytest.sock"


def third_party_modules(workdir: Path, pytest_args: list[str]) -> list[str]:
    """Modules the tests' collection imports, auvfleet and the tests left out."""
    probe = (
        "import json, sys, pytest\n"
        f"pytest.main({pytest_args!r} + ['--collect-only', '-q'])\n"
        "print('MODULES=' + json.dumps(sorted(sys.modules)))\n"
    )
    env = dict(os.environ, **test_env(workdir))
    out = subprocess.run(
        [sys.executable, "-c", probe], cwd=workdir, env=env, capture_output=True, text=True
    ).stdout
    names = json.loads(out.rpartition("MODULES=")[2])
    local = ("auvfleet", "tests", "conftest", "test_", "fuzz_cases", "__main__")
    return [n for n in names if not n.startswith(local)]


def test_env(workdir: Path) -> dict[str, str]:
    """The test command's environment variables, paths made absolute under ``workdir``."""
    env = json.loads((workdir / "warm-env.json").read_text())
    for name in ("PYTHONPATH", "NUMBA_CACHE_DIR"):
        if name in env:
            env[name] = str(workdir / env[name])
    return env


def serve(workdir: Path, pytest_args: list[str], timeout: float) -> None:
    """Answer test commands on ``workdir/pytest.sock`` until killed."""
    os.environ.update(test_env(workdir))
    for name in third_party_modules(workdir, pytest_args):
        try:
            importlib.import_module(name)
        except Exception:  # imports only in its own context; the child imports it if needed
            continue
    sock_path = workdir / SOCKET
    sock_path.unlink(missing_ok=True)
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(sock_path))
    server.listen(1)
    print(f"warm pytest runner ready on {sock_path}", flush=True)
    while True:
        conn, _ = server.accept()
        with conn:
            args = json.loads(conn.makefile().readline())
            pid = os.fork()
            if pid == 0:
                server.close()
                os.chdir(workdir)
                sys.path[:0] = os.environ.get("PYTHONPATH", "").split(os.pathsep)
                sys.dont_write_bytecode = True
                signal.alarm(int(timeout))  # a mutant stuck in a loop dies by SIGALRM
                log = os.open(workdir / "last-test.log", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
                os.dup2(log, 1)
                os.dup2(log, 2)
                import pytest

                os._exit(int(pytest.main(args)))
            _, status = os.waitpid(pid, 0)
            try:
                conn.sendall(f"{os.waitstatus_to_exitcode(status)}\n".encode())
            except BrokenPipeError:  # cosmic-ray timed the client out and killed it
                pass


def client(sock_path: str, pytest_args: list[str]) -> int:
    """Send one test command to the warm runner; its exit code is pytest's (1 if it died)."""
    conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    conn.connect(sock_path)
    with conn:
        conn.sendall((json.dumps(pytest_args) + "\n").encode())
        code = int(conn.makefile().readline() or 1)
    return code if code >= 0 else 1


def function_lines(
    source: str, names: list[str], skip_nested: list[str]
) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """Line spans of the named functions (``name`` or ``Class.name``), and of the functions
    nested in them whose names are in ``skip_nested``."""
    found = {}
    for node in ast.parse(source).body:
        if isinstance(node, ast.ClassDef):
            for sub in node.body:
                if isinstance(sub, ast.FunctionDef):
                    found[f"{node.name}.{sub.name}"] = sub
        elif isinstance(node, ast.FunctionDef):
            found[node.name] = node
    missing = [n for n in names if n not in found]
    if missing:
        raise SystemExit(f"no function {missing} in the module")
    spans = [(found[n].lineno, found[n].end_lineno) for n in names]
    nested = [
        (sub.lineno, sub.end_lineno)
        for n in names
        for sub in ast.walk(found[n])
        if isinstance(sub, ast.FunctionDef) and sub is not found[n] and sub.name in skip_nested
    ]
    return spans, nested


def skip_outside_scope(workdir: Path, module: str) -> None:
    """Mark as skipped the mutants outside the config's ``[scope] functions``, if any, and
    those inside its ``skip_nested`` functions (the wording of a message, say)."""
    config = tomllib.loads((CONFIGS / f"{module}.toml").read_text())
    scope = config.get("scope", {})
    if not scope.get("functions"):
        return
    source = (workdir / config["cosmic-ray"]["module-path"]).read_text()
    spans, nested = function_lines(source, scope["functions"], scope.get("skip_nested", []))
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import WorkerOutcome, WorkResult

    def in_scope(line: int) -> bool:
        inside = any(lo <= line <= hi for lo, hi in spans)
        return inside and not any(lo <= line <= hi for lo, hi in nested)

    with use_db(str(workdir / "session.sqlite"), WorkDB.Mode.open) as db:
        for item in list(db.pending_work_items):
            if not in_scope(item.mutations[0].start_pos[0]):
                db.set_result(
                    item.job_id,
                    WorkResult(output="Out of scope", worker_outcome=WorkerOutcome.SKIPPED),
                )


def reopen_survivors(module: str, workdir: Path) -> None:
    """Copy src/ and tests/ again and forget the results of the survivors not listed as
    equivalent, so that exec runs them again (and any mutant not run yet).

    The session's mutants are positions in the module under test: if that file changed
    since ``init``, the session is stale and is not reopened."""
    path = tomllib.loads((CONFIGS / f"{module}.toml").read_text())["cosmic-ray"]["module-path"]
    if (REPO / path).read_bytes() != (workdir / path).read_bytes():
        raise SystemExit(f"{path} changed since the session began: run it anew")
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc")
    for folder in ("src", "tests"):  # the rest of the code may have moved on (a merge)
        shutil.rmtree(workdir / folder)
        shutil.copytree(REPO / folder, workdir / folder, ignore=ignore)
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome

    equivalent = equivalents(module)
    with use_db(str(workdir / "session.sqlite"), WorkDB.Mode.open) as db:
        again = [
            item.job_id
            for item, result in db.completed_work_items
            if result.test_outcome == TestOutcome.SURVIVED and mutant_name(item) not in equivalent
        ]
    with sqlite3.connect(workdir / "session.sqlite") as db:
        db.executemany("DELETE FROM work_results WHERE job_id = ?", [(j,) for j in again])
    print(f"{len(again)} survivors to run again")


def equivalents(module: str) -> dict[str, str]:
    table = tomllib.loads((CONFIGS / "equivalent.toml").read_text())
    return table.get(module, {})


def report(module: str, workdir: Path) -> dict[str, int]:
    """Count the session's outcomes and print the survivors not listed as equivalent."""
    # Read the session itself: `cosmic-ray dump` fails on the filters' skipped items.
    # (Imported here: the client, run once per mutant, needs none of it.)
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome

    with use_db(str(workdir / "session.sqlite"), WorkDB.Mode.open) as db:
        results = dict((item.job_id, result) for item, result in db.completed_work_items)
        items = list(db.work_items)
    equivalent = equivalents(module)
    counts = dict.fromkeys(("mutants", "killed", "survived", "equivalent", "timeout", "pending"), 0)
    survivors = []
    seen_equivalent = set()
    for item in items:
        result = results.get(item.job_id)
        if result is not None and result.worker_outcome == WorkerOutcome.SKIPPED:
            continue  # an excluded operator, or outside the scope
        counts["mutants"] += 1
        name = mutant_name(item)
        if result is None:
            counts["pending"] += 1
        elif name in equivalent:
            counts["equivalent"] += 1
            seen_equivalent.add(name)
        elif result.test_outcome == TestOutcome.SURVIVED:
            counts["survived"] += 1
            survivors.append((name, result.diff or ""))
        else:
            counts["killed"] += 1
            counts["timeout"] += result.output == "timeout"
    for name, diff in survivors:
        print(f"SURVIVED {name}\n{diff}")
    for name in sorted(set(equivalent) - seen_equivalent):
        print(f"listed as equivalent but not a survivor of this session: {name}")
    scored = counts["mutants"] - counts["equivalent"] - counts["pending"]
    score = 100.0 * counts["killed"] / scored if scored else float("nan")
    print(
        "| module | mutants | killed | survived | equivalent | timeout | score |\n"
        f"| {module} | {counts['mutants']} | {counts['killed']} | {counts['survived']} "
        f"| {counts['equivalent']} | {counts['timeout']} | {score:.1f} % |"
        + (f" ({counts['pending']} pending)" if counts["pending"] else "")
    )
    return counts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("module", help="a config name in benchmarks/mutation/, e.g. obstacles")
    parser.add_argument("--workdir", type=Path, default=None)
    parser.add_argument(
        "--report", action="store_true", help="only report an existing session in --workdir"
    )
    parser.add_argument(
        "--rerun-survivors",
        action="store_true",
        help="copy tests/ again and run the session's survivors (after adding tests)",
    )
    parser.add_argument(
        "--cold", action="store_true", help="run the configs' test command as it is, no warm runner"
    )
    if argv is None:
        argv = sys.argv[1:]
    if argv[:1] == ["--client"]:
        return client(argv[1], argv[2:])
    if argv[:1] == ["--serve"]:
        serve(Path(argv[1]), argv[3:], float(argv[2]))
        return 0
    args = parser.parse_args(argv)
    if not re.fullmatch(r"[a-z_]+", args.module) or not (CONFIGS / f"{args.module}.toml").exists():
        parser.error(f"no config benchmarks/mutation/{args.module}.toml")
    workdir = args.workdir or Path("/tmp/auvfleet-mutation") / args.module
    if args.rerun_survivors:
        reopen_survivors(args.module, workdir)
        config = write_config(args.module, workdir, warm=not args.cold)
    elif not args.report:
        config = prepare(args.module, workdir, warm=not args.cold)
        run(["cosmic-ray", "init", config.name, "session.sqlite"], workdir)
        run(["cr-filter-operators", "session.sqlite", config.name], workdir)
        skip_outside_scope(workdir, args.module)
    if not args.report:
        warm_jit_cache(args.module, workdir)
        server = None
        if not args.cold:
            settings = tomllib.loads(config.read_text())["cosmic-ray"]
            pytest_args = settings["test-command"].partition(" --client ")[2].split()[1:]
            (workdir / SOCKET).unlink(missing_ok=True)  # a stale one from an earlier run
            serve_cmd = [sys.executable, __file__, "--serve", str(workdir)]
            server = subprocess.Popen([*serve_cmd, str(settings["timeout"]), *pytest_args])
            while not (workdir / SOCKET).exists():
                if server.poll() is not None:
                    raise SystemExit("the warm pytest runner did not start")
                time.sleep(1)
        try:
            run(["cosmic-ray", "baseline", config.name], workdir)
            run(["cosmic-ray", "exec", config.name, "session.sqlite"], workdir)
        finally:
            if server is not None:
                server.terminate()
    report(args.module, workdir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
