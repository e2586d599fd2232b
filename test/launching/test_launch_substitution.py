"""Tests of the $(...) substitutions."""

from pathlib import Path

import pytest

from softinduct_ros.launching.errors import SubstitutionError
from softinduct_ros.launching.substitution import SubstitutionContext, substitute


def _context(tmp_path: Path, **variables: str) -> SubstitutionContext:
    return SubstitutionContext(
        variables=variables,
        environ={"HOME_ROBOT": "/robots/one"},
        launch_file=tmp_path / "x.launch.yaml",
        find_package_share=lambda pkg: Path("/share") / pkg,
        find_package_prefix=lambda pkg: Path("/prefix") / pkg,
    )


def test_var_and_text_around_it(tmp_path: Path) -> None:
    assert substitute("rate=$(var rate) Hz", _context(tmp_path, rate="100")) == "rate=100 Hz"


def test_env_set_and_default(tmp_path: Path) -> None:
    context = _context(tmp_path)
    assert substitute("$(env HOME_ROBOT)", context) == "/robots/one"
    assert substitute("$(env MISSING 'two words')", context) == "two words"


def test_nested_substitution(tmp_path: Path) -> None:
    context = _context(tmp_path, pkg="softinduct_ros")
    assert substitute("$(find-pkg-share $(var pkg))/config", context) == "/share/softinduct_ros/config"


def test_dirname_and_filename(tmp_path: Path) -> None:
    context = _context(tmp_path)
    assert substitute("$(dirname)/a.yaml", context) == f"{tmp_path.resolve()}/a.yaml"
    assert substitute("$(filename)", context) == str((tmp_path / "x.launch.yaml").resolve())


def test_undefined_variable_names_it_and_the_fix(tmp_path: Path) -> None:
    with pytest.raises(SubstitutionError, match=r"'speed' is not defined \(defined here: rate\).*speed:=VALUE"):
        substitute("$(var speed)", _context(tmp_path, rate="1"))


def test_unset_environment_variable_without_default(tmp_path: Path) -> None:
    with pytest.raises(SubstitutionError, match="environment variable 'NOPE' is not set"):
        substitute("$(env NOPE)", _context(tmp_path))


@pytest.mark.parametrize(("text", "message"), [
    ("$(eval 1+1)", "unknown substitution"),
    ("$(var rate", "unterminated substitution"),
    ("$(env 'A)", "unterminated quote"),
    ("$(var a b)", r"takes 1 argument\(s\), got 2"),
])
def test_malformed_substitutions(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(SubstitutionError, match=message):
        substitute(text, _context(tmp_path, a="1"))
