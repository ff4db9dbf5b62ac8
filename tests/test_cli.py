"""The command line as a user runs it: exit codes, output formats, batch files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fuzzyengine.cli import main

TIPPER = "rulesets/examples/tipper.yaml"
BROKEN = "tests/fixtures/invalid/names_unknown_terms.yaml"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_validate_exit_codes_say_valid_invalid_or_unusable(capsys) -> None:
    assert run(capsys, "validate", TIPPER)[0] == 0
    code, out, err = run(capsys, "validate", BROKEN, TIPPER)
    assert code == 1
    assert f"{BROKEN}:" in out and "error[E2" in out
    assert err.startswith("invalid: ")
    code, _, err = run(capsys, "validate", "no/such/file.yaml")
    assert code == 2 and "no such file or folder: no/such/file.yaml" in err


def test_validate_walks_folders_and_every_shipped_config_is_valid(capsys) -> None:
    code, out, err = run(capsys, "validate", "rulesets", "worlds")
    assert (code, out) == (0, ""), out
    assert err.startswith("valid: 0 errors")


def test_validate_json_has_the_documented_shape(capsys) -> None:
    code, out, _ = run(capsys, "validate", "--format", "json", BROKEN)
    assert code == 1
    problems = json.loads(out)
    assert problems and set(problems[0]) == {"file", "line", "column", "severity", "code",
                                             "message"}
    assert all(p["file"] == BROKEN and p["line"] > 0 for p in problems)


def test_validate_github_format_emits_workflow_annotations(capsys) -> None:
    _, out, _ = run(capsys, "validate", "--format", "github", BROKEN)
    first = out.splitlines()[0]
    assert first.startswith(f"::error file={BROKEN},line=") and ",title=E" in first


def test_infer_prints_outputs_as_json(capsys) -> None:
    code, out, _ = run(capsys, "infer", TIPPER, "--input", "service=3", "--input", "food=8",
                       "--json")
    assert code == 0
    outputs = json.loads(out)["outputs"]
    assert set(outputs) == {"tip"} and 0.0 < outputs["tip"] < 30.0


def test_infer_refuses_missing_and_unknown_inputs_by_name(capsys) -> None:
    for argv, message in [(["--input", "service=3"], "missing --input for food"),
                          (["--input", "service=3", "--input", "food=1", "--input", "speed=2"],
                           "no input called speed"),
                          (["--input", "service=lots", "--input", "food=1"],
                           "expected a number, found 'lots'")]:
        code, _, err = run(capsys, "infer", TIPPER, *argv)
        assert code == 2 and message in err, err


def test_infer_needs_a_behaviour_name_when_there_are_several(capsys) -> None:
    code, _, err = run(capsys, "infer", "rulesets/navigator", "--input", "psi=0", "--input", "z=1")
    assert code == 1 and "avoidance" in err and "goal_seeking" in err
    code, out, _ = run(capsys, "infer", "rulesets/navigator", "--behaviour", "goal_seeking",
                       "--input", "psi=0", "--input", "z=1", "--json")
    assert code == 0 and set(json.loads(out)["outputs"]) == {"v", "dtheta"}


def test_batch_appends_output_columns_and_matches_single_evaluations(capsys, tmp_path) -> None:
    batch = tmp_path / "in.csv"
    batch.write_text("food,service,note\n8,3,a\n1,9,b\n5,5,c\n", encoding="utf-8")
    out_file = tmp_path / "out.csv"
    assert run(capsys, "infer", TIPPER, "--batch", str(batch), "-o", str(out_file))[0] == 0
    lines = out_file.read_text(encoding="utf-8").splitlines()
    assert lines[0] == "food,service,note,tip"
    for line in lines[1:]:
        food, service, _, tip = line.split(",")
        _, single, _ = run(capsys, "infer", TIPPER, "--input", f"service={service}",
                           "--input", f"food={food}", "--json")
        assert float(tip) == json.loads(single)["outputs"]["tip"]
    code, stdout, _ = run(capsys, "infer", TIPPER, "--batch", str(batch))
    assert code == 0 and stdout.splitlines() == lines


def test_batch_errors_name_the_file_and_row(capsys, tmp_path: Path) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text("service,food\n1,2\n3,x\n", encoding="utf-8")
    code, _, err = run(capsys, "infer", TIPPER, "--batch", str(bad))
    assert code == 1 and "bad.csv:3: expected 2 numeric columns" in err
    headless = tmp_path / "headless.csv"
    headless.write_text("service\n1\n", encoding="utf-8")
    code, _, err = run(capsys, "infer", TIPPER, "--batch", str(headless))
    assert code == 1 and "header lacks input column(s) food" in err


def test_explain_lists_the_rules_that_fired(capsys) -> None:
    code, out, _ = run(capsys, "explain", "rulesets/navigator", "--behaviour", "avoidance",
                       "--input", "d1=0.5", "--input", "d2=1.2", "--input", "d3=0.4",
                       "--input", "d4=1.5", "--input", "d5=1.8")
    assert code == 0
    assert "rules fired: 2" in out
    assert "0.5000  #35: if d1 is VN and d2 is NR and d3 is VN" in out
    code, out, _ = run(capsys, "explain", TIPPER, "--input", "service=3", "--input", "food=8",
                       "--json")
    report = json.loads(out)
    assert report["behaviour"] == "tipping" and report["fired"]
    assert report["fired"] == sorted(report["fired"], key=lambda r: -r["strength"])


def test_a_broken_ruleset_gives_diagnostics_not_a_traceback(capsys) -> None:
    code, _out, err = run(capsys, "infer", BROKEN, "--input", "x=1")
    assert code == 1 and "Traceback" not in err
    assert f"{BROKEN}:" in err and "error[" in err


def test_import_then_export_round_trips_through_the_cli(capsys, tmp_path) -> None:
    imported = tmp_path / "tipper.yaml"
    assert run(capsys, "import", "tests/fixtures/interop/tipper.fll", "-o", str(imported))[0] == 0
    assert run(capsys, "validate", str(imported))[0] == 0
    code, fll, _ = run(capsys, "export", str(imported), "--to", "fll")
    assert code == 0 and fll.startswith("# Exported by fuzzyengine") and "RuleBlock:" in fll
    again = tmp_path / "again.fll"
    again.write_text(fll, encoding="utf-8")
    reimported = tmp_path / "again.yaml"
    assert run(capsys, "import", str(again), "-o", str(reimported))[0] == 0
    from fuzzyengine import load

    assert load(reimported).behaviours == load(imported).behaviours


def test_import_writes_nothing_that_does_not_validate(capsys, tmp_path) -> None:
    """An 'or' under fuzzylite's UnboundedSum disjunction converts, but fuzzyengine refuses it
    (E428): import exits 1 with that error, located in the YAML it would have written, and
    writes nothing (it used to exit 0, and infer refused the file later)."""
    fll = (tmp_path / "tipper.fll")
    text = Path("tests/fixtures/interop/tipper.fll").read_text(encoding="utf-8")
    assert "disjunction: Maximum" in text and " or " in text
    fll.write_text(text.replace("disjunction: Maximum", "disjunction: UnboundedSum"),
                   encoding="utf-8")
    out = tmp_path / "tipper.yaml"
    code, _, err = run(capsys, "import", str(fll), "-o", str(out))
    assert code == 1 and not out.exists()
    first, second = err.splitlines()[:2]
    assert first == (f"{fll}:1:1: error[E085]: tipper.fll converts to a ruleset that does not "
                     "validate (its 1 error below); nothing was written")
    assert second.startswith(f"{out} (not written):") and "error[E428]" in second


def test_import_reports_syntax_errors_with_their_position(capsys, tmp_path) -> None:
    bad = tmp_path / "bad.fll"
    bad.write_text("if x\n", encoding="utf-8")
    code, _, err = run(capsys, "import", str(bad))
    assert code == 1 and f"{bad}:1:4: error[E080]: expected ':', found 'x'" in err


LOCAL_MINIMUM = ("--world", "worlds/local_minimum.yaml")
FORCE_FIELD = ("run", "rulesets/navigator/selector.yaml", "--controller", "force-field")


@pytest.mark.parametrize(("argv", "message"), [
    (("train", "rulesets/navigator/navigator.yaml", "--seed", "-1", "--out", "x"),
     "argument --seed: must be a whole number >= 0; found '-1'"),
    (("import", "tests/fixtures/interop/tipper.fll", "--threshold", "nan"),
     "argument --threshold: must be a finite number in [0, 1]; found 'nan'"),
    (("import", "tests/fixtures/interop/tipper.fll", "--resolution", "0"),
     "argument --resolution: must be a whole number >= 1; found '0'"),
    (("infer", TIPPER, "--input", "service"), "--input must look like NAME=VALUE; found 'service'"),
    (("infer", TIPPER, "--input", "service=3", "--input", "service=4", "--input", "food=2"),
     "--input service is given twice (3 and 4)"),
    (("infer", TIPPER, "--input", "service=3"), "missing --input for food"),
    (("infer", TIPPER, "--input", "service=3", "--batch", "x.csv"),
     "give --input or --batch, not both"),
    ((*FORCE_FIELD, *LOCAL_MINIMUM, "--episodes", "0"),
     "argument --episodes: must be a whole number from 1 to 10,000; found '0'"),
    ((*FORCE_FIELD, *LOCAL_MINIMUM, "--episodes", "1000000000"),  # refused before allocating
     "argument --episodes: must be a whole number from 1 to 10,000; found '1000000000'"),
    (("plot", "surface", TIPPER, "--points", "100000", "-o", "s.png"),  # 74.5 GiB asked
     "argument --points: must be a whole number from 2 to 1,001; found '100000'"),
    ((*FORCE_FIELD, *LOCAL_MINIMUM, "--seed", "-3"),
     "argument --seed: must be a whole number >= 0; found '-3'"),
    ((*FORCE_FIELD, *LOCAL_MINIMUM, "--near-collision", "0"),
     "argument --near-collision: must be a finite number in (0, inf]; found '0'"),
    ((*FORCE_FIELD, *LOCAL_MINIMUM, "--goal", "1,2"),
     "--goal must be a name or X,Y,TOL (three numbers); found '1,2'"),
    (("suite", "worlds/families/generalisation.yaml", "--ruleset", TIPPER, "--seed", "-1"),
     "argument --seed: must be a whole number >= 0; found '-1'"),
])
def test_a_bad_option_or_value_exits_2_with_the_option_named(capsys, argv, message) -> None:
    """docs/cli.md's contract: 2 for every bad option or option value, per command."""
    try:
        code = main(list(argv))
    except SystemExit as exc:   # argparse's own usage errors
        code = int(exc.code or 0)
    err = capsys.readouterr().err
    assert code == 2 and message in err, err


def test_version_and_a_csv_with_a_byte_order_mark(capsys, tmp_path) -> None:
    with pytest.raises(SystemExit) as stopped:
        main(["--version"])
    assert stopped.value.code == 0 and capsys.readouterr().out.strip() == "fuzzyengine 0.1.0"
    batch = tmp_path / "bom.csv"
    batch.write_bytes(b"\xef\xbb\xbfservice,food\n3,8\n")   # as spreadsheet programs write it
    code, out, _ = run(capsys, "infer", TIPPER, "--batch", str(batch))
    plain = tmp_path / "plain.csv"
    plain.write_text("service,food\n3,8\n", encoding="utf-8")
    assert code == 0 and out == run(capsys, "infer", TIPPER, "--batch", str(plain))[1]
