"""``docs/make_results.py --check``: a result is stale once what produced it changed after it was
generated, and is named; one that nothing has changed since, or whose producing files are the same
after a rebase, is not. On a repository made for the test (git)."""

import subprocess
from pathlib import Path

import pytest


def git(repo: Path, *args) -> str:
    return subprocess.run(
        ["git", *args], cwd=repo, capture_output=True, text=True, check=True
    ).stdout.strip()


@pytest.fixture
def repo(tmp_path) -> Path:
    """A repository shaped like this one: the package, its models, pyproject, docs/results."""
    for path in ("drake_contact/law.py", "drake_contact/bench/law.py", "models/tool.sdf"):
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / path).write_text("one\n")
    (tmp_path / "pyproject.toml").write_text("[project]\n")
    (tmp_path / "docs" / "results").mkdir(parents=True)
    git(tmp_path, "init", "-q")
    git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "add", ".")
    git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "code")
    return tmp_path


def commit(repo: Path, path: str, text: str) -> str:
    (repo / path).write_text(text)
    git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qam", f"change {path}")
    return git(repo, "rev-parse", "--short", "HEAD")


def generated(make_results, repo: Path, result, commit: str, digest: str | None) -> None:
    folder = repo / "docs" / "results" / result.name
    folder.mkdir(parents=True, exist_ok=True)
    lines = [make_results.command_line(result), f"drake_contact 0.1.0 (git {commit}), drake x"]
    if digest is not None:
        lines.append(f"produced by {digest}")
    (folder / "command.txt").write_text("\n".join(lines) + "\n")


def test_a_result_is_stale_once_what_produced_it_changed_and_is_named(make_results, repo):
    docs = repo / "docs"
    root = docs / "results"
    result = make_results.Result("leave", "table1", ("run", "leave"), ("metrics.json",))
    bench = make_results.Result(
        "bench_law", "bench", ("bench", "law"), ("bench.json",),
        produced_by=make_results.BENCH_PRODUCER,
    )  # fmt: skip
    head = git(repo, "rev-parse", "--short", "HEAD")
    for r in (result, bench):
        generated(make_results, repo, r, head, make_results.producer_digest(r, cwd=docs))
        assert make_results.staleness(r, root, docs) is None
    # The benchmarks' own code changed: only the benchmark is stale.
    changed = commit(repo, "drake_contact/bench/law.py", "two\n")
    assert make_results.staleness(result, root, docs) is None
    assert changed in make_results.staleness(bench, root, docs)
    # The law changed: the run is stale too, named with the change.
    changed = commit(repo, "drake_contact/law.py", "two\n")
    why = make_results.staleness(result, root, docs)
    assert why is not None and head in why and changed in why
    # A result of the commit before, recorded without a digest: by its commit's history.
    generated(make_results, repo, result, head, None)
    assert changed in make_results.staleness(result, root, docs)
    generated(make_results, repo, result, changed, None)
    assert make_results.staleness(result, root, docs) is None


def test_a_rebased_result_checks_by_its_digest_and_a_dirty_or_changed_command_is_stale(
    make_results, repo
):
    docs = repo / "docs"
    root = docs / "results"
    result = make_results.Result("leave", "table1", ("run", "leave"), ("metrics.json",))
    digest = make_results.producer_digest(result, cwd=docs)
    generated(make_results, repo, result, "0123abc", digest)  # a commit rebased away
    assert make_results.staleness(result, root, docs) is None
    commit(repo, "drake_contact/law.py", "two\n")
    assert "not in this history" in make_results.staleness(result, root, docs)
    generated(make_results, repo, result, "0123abc-dirty", "dirty")
    assert "uncommitted" in make_results.staleness(result, root, docs)
    other = make_results.Result("leave", "table1", ("run", "leave", "--compare"), ("m.json",))
    assert "command changed" in make_results.staleness(other, root, docs)
    assert (
        make_results.staleness(make_results.Result("never", "p", ("run", "x"), ()), root, docs)
        is None
    )  # not generated: not stale, the index lists it as not generated


def test_the_robots_package_that_no_result_counts_is_imported_only_by_its_verbs_when_they_run():
    """``make_results``' producers leave out ``drake_contact/hardware``: true only while no
    module imports it but the hardware verb's handler and ``bench hardware`` (not a result), and
    those only inside the functions that run them, never when the CLI is imported."""
    import ast

    package = Path(__file__).resolve().parents[1] / "drake_contact"
    verbs = {"cli/hardware.py", "bench/hardware.py"}
    wrong = set()
    for path in package.rglob("*.py"):
        where = path.relative_to(package).as_posix()
        if where.startswith("hardware/"):
            continue
        tree = ast.parse(path.read_text())
        top_level = set(tree.body)
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            if any(n.startswith("drake_contact.hardware") for n in names):
                if where not in verbs or node in top_level:
                    wrong.add(where)
    assert wrong == set(), wrong
