"""Where the project's RDDL domains and instances live, and how they are named."""

from __future__ import annotations

from pathlib import Path

from tamp_mj.errors import InstanceError, UsageError

RDDL_DIR = Path(__file__).resolve().parent.parent / "rddl"

DOMAINS: dict[str, Path] = {
    "deterministic": RDDL_DIR / "domain.rddl",
    "stochastic": RDDL_DIR / "domain_stochastic.rddl",
    "concurrent": RDDL_DIR / "domain_concurrent.rddl",
    "concurrent-stochastic": RDDL_DIR / "domain_concurrent_stochastic.rddl",
}
"""Domain names: one primitive per step (deterministic, stochastic) or concurrent steps (tamp_mj.pipeline)."""

INSTANCE_NUMBERS = (0, 1, 2, 3)

TEST_DOMAIN = RDDL_DIR / "test_domain.rddl"
TEST_INSTANCE = RDDL_DIR / "test_instance.rddl"


def domain_path(domain: str | Path) -> Path:
    """The domain file for a domain name (a key of DOMAINS) or the path of a file; InstanceError naming the field otherwise."""
    if str(domain) in DOMAINS:
        return DOMAINS[str(domain)]
    if _looks_like_a_name(str(domain)):
        raise InstanceError(domain, "domain", f"unknown domain; use one of {', '.join(DOMAINS)} or the path of a domain file")
    return _existing_file(domain, "domain")


def instance_path(instance: int | str | Path) -> Path:
    """The instance file for an instance number (0 to 3) or the path of a file; InstanceError naming the field otherwise."""
    text = str(instance)
    if text.isdigit():
        if int(text) in INSTANCE_NUMBERS:
            return RDDL_DIR / f"instance{int(text)}.rddl"
        raise InstanceError(
            text, "instance", f"unknown instance number; the paper's instances are {', '.join(map(str, INSTANCE_NUMBERS))}"
        )
    return _existing_file(instance, "instance")


def _looks_like_a_name(text: str) -> bool:
    """A word such as 'stochastc', not a path: no directory part and no file suffix."""
    return bool(text.strip()) and "/" not in text and not Path(text).suffix


def _existing_file(given: str | Path, field: str) -> Path:
    """`given` as the path of an existing file, of any name; InstanceError saying what it is instead."""
    wanted = f"{', '.join(DOMAINS)} or the path of a domain file" if field == "domain" else "0..3 or the path of an instance file"
    if not str(given).strip():
        raise UsageError(field, f"is empty; give {wanted}")
    path = Path(given)
    if path.is_dir():
        raise InstanceError(path, field, f"is a directory; give {wanted}")
    if not path.exists():
        raise InstanceError(path, field, "no such file")
    if not path.is_file():
        raise InstanceError(path, field, "is not a regular file")
    return path
