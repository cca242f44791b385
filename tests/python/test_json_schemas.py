# Every JSON document anisofit writes names its schema ("schema", "schema_version") and is valid
# against docs/schemas/<name>.schema.json; the schemas are valid JSON Schema (draft 2020-12) and
# strict enough that a document with a key dropped or renamed fails. The readers accept a
# document without the two keys and refuse one of another kind or of a newer version.
#
# Needs python3, jsonschema and the binary only (CTest runs this file with or without the
# Python module; the module's FitResult.to_json() is checked when the module is there).
import copy
import json
import pathlib
import shutil

import jsonschema
import pytest

from conftest import SOURCE_DIR, run_cli

SCHEMA_DIR = SOURCE_DIR / "docs" / "schemas"
NAMES = ["fit", "eval", "eval-samples", "synth-manifest", "synth-summary", "compare-report",
         "render", "stability", "batch-summary"]

# How a command is asked for its JSON: the one place that spells the options.
#   printed_json: the document a command prints on standard output;
#   written_json: the document a command writes into a file it is given.
def printed_json(command, *args):
    return json.loads(run_cli(command, *args, "--json").stdout)


def written_json(path, command, *args):
    run_cli(command, *args, "--json-out", path)
    return json.loads(pathlib.Path(path).read_text())


def load_schemas():
    return {p.name.removesuffix(".schema.json"): json.loads(p.read_text())
            for p in sorted(SCHEMA_DIR.glob("*.schema.json"))}


SCHEMAS = load_schemas()


def validator(name):
    # The schemas refer to each other by file name (compare-report.schema.json to the fit
    # result in fit.schema.json): both jsonschema's registry (4.18 and later) and its older
    # resolver (Debian 12 has 4.10) are given every file under that name.
    schema = SCHEMAS[name]
    by_file = {f"{n}.schema.json": s for n, s in SCHEMAS.items()}
    try:
        from referencing import Registry, Resource
        from referencing.jsonschema import DRAFT202012
    except ImportError:
        resolver = jsonschema.RefResolver(base_uri=f"{name}.schema.json", referrer=schema,
                                          store=by_file)
        return jsonschema.Draft202012Validator(schema, resolver=resolver)
    registry = Registry().with_resources(
        (uri, Resource.from_contents(s, default_specification=DRAFT202012))
        for uri, s in by_file.items())
    # The root is looked up through the registry so that its relative references resolve.
    return jsonschema.Draft202012Validator(
        {"$ref": f"{name}.schema.json"}, registry=registry)


def errors(name, document):
    return [e.message for e in validator(name).iter_errors(document)]


def test_the_schemas_are_valid_json_schema_and_one_per_document():
    assert sorted(SCHEMAS) == sorted(NAMES)
    for name, schema in SCHEMAS.items():
        jsonschema.Draft202012Validator.check_schema(schema)
        assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
        assert schema["properties"]["schema"] == {"const": "anisofit-" + name}, name
        assert schema["properties"]["schema_version"] == {"const": 1}, name


def synth(out, *extra, seed=1, ks="0.8"):
    return printed_json("synth", "--model", "takagi", "--param", "a=0.1", "--param", "b=0.4",
                        "--param", "c=1", "--param", f"ks={ks}", "--param", "kd=0.1", "--design",
                        "random", "--count", "300", "--noise-rel", "0.01", "--seed", str(seed),
                        "--out", out, *extra)


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """Every kind of document, from small synthetic data: {schema name: [(what, document)]}."""
    d = tmp_path_factory.mktemp("outputs")
    docs = {name: [] for name in NAMES}

    def add(name, what, document):
        docs[name].append((what, document))

    samples = d / "s.csv"
    add("synth-summary", "synth --json", synth(samples))
    add("synth-manifest", "synth's manifest", json.loads((d / "s.json").read_text()))
    rgb = d / "rgb.csv"
    synth(rgb, "--outliers", "0.01", "--outlier-mode", "multiply", seed=2, ks="0.9,0.8,0.6")
    add("synth-manifest", "synth's manifest, RGB, outliers", json.loads((d / "rgb.json").read_text()))
    for bundled in sorted((SOURCE_DIR / "data" / "synthetic").glob("*.json")):  # the other designs
        add("synth-manifest", f"data/synthetic/{bundled.name}", json.loads(bundled.read_text()))

    model = ["--model", "takagi", "--param", "a=1", "--param", "b=5", "--param", "c=40",
             "--param", "ks=1"]
    add("eval", "eval --json", printed_json(
        "eval", *model, "--theta-i", "30", "--phi-i", "0", "--theta-o", "30", "--phi-o", "180"))
    add("eval", "eval --json, RGB at theta_i 90 (no BRDF)", printed_json(
        "eval", *model[:-1], "ks=0.9,0.8,0.6", "--theta-i", "90", "--phi-i", "0",
        "--theta-o", "30", "--phi-o", "180"))
    add("eval", "eval --json, lambert (no lobe)", printed_json(
        "eval", "--model", "lambert", "--param", "kd=0.3", "--theta-i", "30", "--phi-i", "0",
        "--theta-o", "30", "--phi-o", "180"))
    add("eval-samples", "eval --samples --json",
        printed_json("eval", *model, "--samples", samples, "--out", d / "e.csv"))

    add("fit", "fit --json FILE", written_json(d / "fit.json", "fit", samples, "--model", "takagi"))
    add("fit", "fit --json on stdout, psi free", printed_json("fit", samples, "--model", "takagi",
                                                             "--free", "psi"))
    add("fit", "fit of RGB samples, ohira", printed_json("fit", rgb, "--model", "ohira"))
    add("fit", "fit, lambert", printed_json("fit", samples, "--model", "lambert"))
    censored = printed_json("fit", samples, "--model", "takagi", "--ceiling", "0.5")
    assert [w["code"] for w in censored["warnings"]].count("saturated") == 1
    add("fit", "fit --ceiling 0.5: a saturated warning", censored)
    add("eval", "eval --json-out, a fit file as --model", written_json(
        d / "eval.json", "eval", "--model", d / "fit.json", "--theta-i", "30", "--phi-i", "0",
        "--theta-o", "30", "--phi-o", "180"))

    report = printed_json("compare", samples, "--out", d / "rep", "--folds", "2")
    add("compare-report", "compare --json", report)
    add("compare-report", "report.json", json.loads((d / "rep" / "report.json").read_text()))

    add("render", "render --json, cylinder", printed_json(
        "render", *model, "--scene", "cylinder", "--light", "60,0", "--view", "50,90",
        "--size", "32x32", "--out", d / "c.exr", "--png", d / "c.png"))
    add("render", "render --json, sphere", printed_json(
        "render", "--model", "takagi,ohira", "--scene", "sphere", "--light", "60,0", "--view",
        "50,90", "--size", "16x16",
        "--out", d / "sphere.exr"))
    add("render", "render --json, every member side by side", printed_json(
        "render", "--model", "lambert,takagi-iso,takagi,ohira", "--scene", "sphere", "--light",
        "60,0", "--view", "50,90", "--size", "8x8", "--out", d / "members.exr"))

    add("stability", "stability --json FILE", written_json(
        d / "stability.json", "stability", "--conditions", "clean", "--methods", "default",
        "--seeds", "1"))

    (d / "materials").mkdir()
    for k in range(2):
        synth(d / "materials" / f"m{k}.csv", seed=10 + k)
    run_cli("compare", d / "materials", "--out", d / "batch", "--folds", "0", "--quiet")
    add("batch-summary", "summary.json", json.loads((d / "batch" / "summary.json").read_text()))
    for k in range(2):
        add("compare-report", f"a batch's m{k}/report.json",
            json.loads((d / "batch" / f"m{k}" / "report.json").read_text()))
    return {"dir": d, "docs": docs}


@pytest.mark.parametrize("name", NAMES)
def test_every_output_names_its_schema_and_is_valid(outputs, name):
    documents = outputs["docs"][name]
    assert documents, f"no document of {name} was made"
    for what, document in documents:
        assert list(document)[:2] == ["schema", "schema_version"], what
        assert document["schema"] == "anisofit-" + name, what
        assert document["schema_version"] == 1, what
        assert errors(name, document) == [], what


def test_compare_prints_the_report_it_writes(outputs):
    (_, printed), (_, written) = outputs["docs"]["compare-report"][:2]
    assert printed == written


def test_the_batch_summary_holds_the_rows_of_the_csv(outputs):
    (_, summary), = outputs["docs"]["batch-summary"]
    csv = (outputs["dir"] / "batch" / "summary.csv").read_text().splitlines()
    assert [row["name"] for row in summary["materials"]] == [line.split(",")[0] for line in csv[1:]]
    for row in summary["materials"]:
        assert row["error"] is None and row["samples"] == 300 and row["selected"]


@pytest.mark.parametrize("name", NAMES)
def test_a_document_with_a_key_dropped_or_renamed_is_invalid(outputs, name):
    # Property: the schema is closed and names what is required, so that the validation above
    # can fail: every key of the document, dropped or renamed, makes it invalid.
    _, document = outputs["docs"][name][0]
    for key in document:
        dropped = {k: v for k, v in document.items() if k != key}
        assert errors(name, dropped), f"{name} without {key} passes"
        renamed = {(k + "_renamed" if k == key else k): v for k, v in document.items()}
        assert errors(name, renamed), f"{name} with {key} renamed passes"


def test_nested_objects_are_checked_too(outputs):
    _, fit = outputs["docs"]["fit"][0]
    broken = copy.deepcopy(fit)
    del broken["rmse_by_region"]["specular"]
    assert errors("fit", broken)
    broken = copy.deepcopy(fit)
    broken["warnings"] = [{"code": "rank_deficient", "message": "m", "ratio": 1e-9}]  # no parameters
    assert errors("fit", broken)
    broken["warnings"] = [{"code": "no_such_code", "message": "m"}]
    assert errors("fit", broken)
    _, report = outputs["docs"]["compare-report"][0]
    broken = copy.deepcopy(report)
    del broken["models"][0]["label"]
    assert errors("compare-report", broken)
    broken = copy.deepcopy(report)
    broken["models"][0]["stderr_renamed"] = broken["models"][0].pop("stderr")
    assert errors("compare-report", broken)


def test_the_modules_fit_json_is_a_valid_fit_document(outputs):
    anisofit = pytest.importorskip("anisofit")
    data = anisofit.load(str(outputs["dir"] / "s.csv"))
    document = json.loads(anisofit.fit(data, "takagi").to_json())
    assert list(document)[:2] == ["schema", "schema_version"]
    assert errors("fit", document) == []


# ---------------------------------------------------------------------------------------------
# The readers: a document without the keys (an earlier anisofit's) is read; one of another kind
# or of a newer version is refused in a sentence naming the file.


def without_schema(document):
    return {k: v for k, v in document.items() if k not in ("schema", "schema_version")}


def write_json(path, document):
    path.write_text(json.dumps(document, indent=2) + "\n")
    return path


def export_status(path, tmp_path):
    return run_cli("export", path, "--to", "explorer", "--out", tmp_path / "model.brdf", check=False)


@pytest.mark.parametrize("kind", ["fit", "compare-report"])
def test_export_reads_fits_and_reports_old_and_new_and_refuses_newer_ones(outputs, tmp_path, kind):
    _, document = outputs["docs"][kind][0]
    assert export_status(write_json(tmp_path / "now.json", document), tmp_path).returncode == 0
    old = write_json(tmp_path / "old.json", without_schema(document))
    assert export_status(old, tmp_path).returncode == 0
    newer = write_json(tmp_path / "newer.json", {**document, "schema_version": 2})
    done = export_status(newer, tmp_path)
    assert done.returncode == 1
    assert f"'{newer}' is a " in done.stderr and "schema_version 2, newer than" in done.stderr


def test_export_refuses_a_document_of_another_kind(outputs, tmp_path):
    manifest = outputs["dir"] / "s.json"
    done = export_status(manifest, tmp_path)
    assert done.returncode == 1
    assert f"'{manifest}' is a synth manifest (schema anisofit-synth-manifest), not a fit file" \
        in done.stderr, done.stderr
    # Another kind under a fit's own keys is refused too: the schema says what the file is.
    _, fit = outputs["docs"]["fit"][0]
    disguised = write_json(tmp_path / "disguised.json", {**fit, "schema": "anisofit-render"})
    done = export_status(disguised, tmp_path)
    assert done.returncode == 1 and "is a render summary" in done.stderr, done.stderr


def copy_samples_with_manifest(outputs, tmp_path, manifest):
    shutil.copy(outputs["dir"] / "s.csv", tmp_path / "s.csv")
    write_json(tmp_path / "s.json", manifest)
    return tmp_path / "s.csv"


def test_fit_checks_an_old_manifest_and_says_when_one_is_newer(outputs, tmp_path):
    manifest = json.loads((outputs["dir"] / "s.json").read_text())
    other = dict(manifest, samples_sha256="0" * 64)  # describes other samples
    samples = copy_samples_with_manifest(outputs, tmp_path, without_schema(other))
    done = run_cli("fit", samples, "--model", "takagi")
    assert "does not describe this file" in done.stderr, done.stderr
    samples = copy_samples_with_manifest(outputs, tmp_path, dict(manifest, schema_version=2))
    done = run_cli("fit", samples, "--model", "takagi")
    assert f"'{tmp_path / 's.json'}' is a synth manifest of schema_version 2" in done.stderr
    # A document of another kind beside the samples (their fit) is no manifest: no warning.
    _, fit = outputs["docs"]["fit"][0]
    samples = copy_samples_with_manifest(outputs, tmp_path, fit)
    assert "manifest" not in run_cli("fit", samples, "--model", "takagi").stderr


def test_synth_replaces_its_manifest_but_not_a_newer_one_or_another_document(outputs, tmp_path):
    manifest = json.loads((outputs["dir"] / "s.json").read_text())
    write_json(tmp_path / "s.json", without_schema(manifest))
    synth(tmp_path / "s.csv")
    assert json.loads((tmp_path / "s.json").read_text())["schema"] == "anisofit-synth-manifest"
    for document, words in ((dict(manifest, schema_version=2), "newer than this anisofit"),
                            (outputs["docs"]["fit"][0][1], "is a fit file (schema anisofit-fit)")):
        kept = write_json(tmp_path / "s.json", document).read_text()
        done = run_cli("synth", "--model", "takagi", "--count", "300", "--design", "random",
                       "--seed", "1", "--out", tmp_path / "s.csv", check=False)
        assert done.returncode == 1 and words in done.stderr, done.stderr
        assert f"'{tmp_path / 's.json'}'" in done.stderr
        assert (tmp_path / "s.json").read_text() == kept


def test_a_batch_skips_an_old_report_and_refuses_a_newer_one(outputs, tmp_path):
    # The fixture's batch, copied: each report made by the command line of the copy's folder.
    batch = tmp_path / "batch"
    shutil.copytree(outputs["dir"] / "batch", batch)
    for k in range(2):
        path = batch / f"m{k}" / "report.json"
        made = json.loads(path.read_text())
        made["command_line"] = made["command_line"].replace(str(outputs["dir"] / "batch"), str(batch))
        write_json(path, made)
    materials = outputs["dir"] / "materials"
    report = batch / "m0" / "report.json"
    document = json.loads(report.read_text())
    args = ("compare", materials, "--out", batch, "--folds", "0")
    write_json(report, without_schema(document))
    done = run_cli(*args)
    assert "m0: skipped, its report is complete and current" in done.stderr, done.stderr

    write_json(report, dict(document, schema_version=2))
    done = run_cli(*args, check=False)
    assert done.returncode == 1
    assert f"'{report}' is a comparison report of schema_version 2" in done.stderr, done.stderr
    assert json.loads(report.read_text())["schema_version"] == 2, "kept"
    assert "m1: skipped" in done.stderr
    summary = json.loads((batch / "summary.json").read_text())
    assert errors("batch-summary", summary) == []
    assert "newer than this anisofit" in summary["materials"][0]["error"]

    write_json(report, dict(document, schema="anisofit-fit"))
    done = run_cli(*args, "--merge", check=False)
    assert done.returncode == 1
    row = json.loads((batch / "summary.json").read_text())["materials"][0]
    assert row["error"].startswith(f"'{report}' is a fit file (schema anisofit-fit)"), row
    assert row["selected"] is None and row["samples"] is None
