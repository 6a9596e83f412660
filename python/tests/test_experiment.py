import json
import pickle
import numpy as np
import pytest

import ilnn


def test_an_experiment_runs_and_returns_numbers():
    r = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 3}).run()
    assert r.summary["controller"] == "ilnn" and r.summary["trials_run"] == 3
    assert r.errors.dtype == np.float64 and r.errors.shape == (3,)
    assert r.final_error == r.errors[-1] < 1e-4
    assert np.array_equal(r.trials["max_abs_error"], r.errors)
    first = r.traces[0]
    assert first["q"].shape == (2001, 2) and first["u"].shape == (2000, 2)
    assert r.state["samples"] == 2000 and not r.diverged and r.saved_to is None


def test_overrides_reach_the_settings_and_bad_keys_name_themselves():
    a = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 2, "controller.deadzone": [2e-4]})
    assert a.trials == 2
    with pytest.raises(ilnn.ConfigError, match="controller.gamma") as one:
        ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"controller.gamma": [-1.0]})
    assert isinstance(one.value, ValueError) and one.value.key == "controller.gamma"
    assert one.value.problems == [("controller.gamma", str(one.value))]
    # Every problem at once, each by its key, when the experiment is loaded.
    with pytest.raises(ilnn.ConfigError, match=r"(?s)controller\.deadzone.*baselines\.pd\.kp") as several:
        ilnn.Experiment.from_toml("examples/two_link.toml",
                                  overrides={"controller.deadzone": [-1.0], "baselines.pd.kp": [-1.0]})
    assert several.value.key is None
    assert [k for k, _ in several.value.problems] == ["controller.deadzone", "baselines.pd.kp"]
    with pytest.raises(ilnn.ConfigError, match="nope") as unknown:
        ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"plant.nope": 1})
    assert unknown.value.key == "plant.nope", unknown.value.key
    with pytest.raises(FileNotFoundError, match="no/such.toml"):
        ilnn.Ilnn.from_experiment("no/such.toml")
    with pytest.raises(FileNotFoundError, match="no/such.toml"):
        ilnn.Experiment.from_toml("no/such.toml")


def test_compare_and_save(tmp_path):
    exp = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 3})
    results = exp.compare(["ilnn", "pd"])
    assert set(results) == {"ilnn", "pd"}
    assert results["ilnn"].final_error < 0.1 * results["pd"].final_error
    with pytest.raises(ValueError, match="unknown controller"):
        exp.compare(["lqr"])
    r = exp.run(out=str(tmp_path / "run"))
    assert (tmp_path / "run" / "trials.csv").is_file() and r.saved_to.endswith("run")


def test_paths_existing_folders_reprs_and_allow_unstable(tmp_path):
    from pathlib import Path

    exp = ilnn.Experiment.from_toml(Path("examples/two_link.toml"), overrides={"trials": 2})
    assert repr(exp) == "Experiment('examples/two_link.toml', trials=2)"
    r = exp.run(out=tmp_path / "run")
    assert r.saved_to.endswith("run") and repr(r).startswith("RunResult(controller='ilnn', trials=2, final_error=")
    # An existing run folder: FileExistsError, saying the argument that replaces it.
    with pytest.raises(FileExistsError, match="force=True"):
        exp.run(out=tmp_path / "run")
    assert exp.run(out=tmp_path / "run", force=True).saved_to.endswith("run")
    (tmp_path / "a_file").write_text("")
    with pytest.raises(FileExistsError, match="choose another `out`") as e:
        exp.run(out=tmp_path / "a_file")
    assert "--" not in str(e.value), "no command-line flag in the Python API's message"

    # Given gains that break the margin are refused, unless allowed.
    hot = {"trials": 1, "controller.gamma": [1e6], "controller.gamma_f": [1e6]}
    with pytest.raises(ValueError, match="allow-unstable|margin"):
        ilnn.Experiment.from_toml("examples/two_link.toml", overrides=hot)
    allowed = ilnn.Experiment.from_toml("examples/two_link.toml", overrides=hot, allow_unstable=True).run()
    assert allowed.summary["trials_run"] >= 1


def _interrupted(tmp_path, name: str, overrides: str, ready: str, setup: str = "") -> dict:
    """Run `exp.run()` of examples/two_link.toml with `overrides` (Python source of a dict) in a child
    process, send it SIGINT half a second after it printed `ready`, and return what it printed of the
    `KeyboardInterrupt`'s run so far (`interrupted`, `trials`, `stopped_in`: the trial and sample a stop within a
    trial reached). Measured in trials and samples, not wall-clock time: a busy machine only moves the stop."""
    import json
    import os
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / name
    script.write_text(
        "import json, logging, sys, time, ilnn\n"
        + setup
        + f"exp = ilnn.Experiment.from_toml('examples/two_link.toml', overrides={overrides})\n"
        + ("print('ready', flush=True)\n" if ready == "ready" else "")
        + "try:\n"
        "    exp.run()\n"
        "    print(json.dumps({'interrupted': False}))\n"
        "except KeyboardInterrupt as e:\n"
        "    s = e.result.summary\n"
        "    print(json.dumps({'interrupted': s['interrupted'], 'trials': s['trials_run'], 'stopped_in': s.get('stopped_in')}))\n"
    )
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True, cwd=os.getcwd())
    assert p.stdout.readline().strip() == ready
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    return json.loads(out.strip().splitlines()[-1])


def test_ctrl_c_stops_a_long_run_promptly_and_keeps_its_result(tmp_path):
    got = _interrupted(tmp_path, "long_run.py", "{'trials': 800}", "ready")
    assert got["interrupted"] is True, got
    # Stopped long before its end (800 trials would take over 30 s), with the whole trials before the stop
    # kept: within the trial under way (`stopped_in` names it) or between two trials (no `stopped_in`).
    stop = got["stopped_in"]
    assert 0 < got["trials"] < 800 and (stop is None or stop["trial"] == got["trials"]), got


@pytest.mark.once
def test_ctrl_c_stops_within_a_long_trial_and_discards_it(tmp_path):
    # One trial of 120 s at 1 ms (120,000 samples, about 1.5 s of wall time): Ctrl-C half a second into it
    # stops at the next sample, not at the trial's end, and the trial is discarded. The child says `started`
    # when the run logs its start (after its set-up).
    started = (
        "class Started(logging.Handler):\n"
        "    def emit(self, record):\n"
        "        if not record.getMessage().startswith('trial '):\n"
        "            print('started', flush=True)\n"
        "log = logging.getLogger('ilnn'); log.setLevel(logging.INFO); log.addHandler(Started())\n"
    )
    overrides = "{'trials': 1, 'reference.duration': 120.0, 'output.traces': 'none'}"
    got = _interrupted(tmp_path, "long_trial.py", overrides, "started", started)
    assert got["interrupted"] is True and got["trials"] == 0, got
    assert got["stopped_in"]["trial"] == 0 and got["stopped_in"]["sample"] < 120_000, got


@pytest.mark.once
def test_an_interrupted_saving_run_resumes_to_the_uninterrupted_result_and_compare_stops_too(tmp_path):
    import json
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "run"
    script = tmp_path / "saving_run.py"
    script.write_text(
        "import json, sys, ilnn\n"
        "exp = ilnn.Experiment.from_toml('examples/two_link.toml', overrides={'trials': 150})\n"
        "print('ready', flush=True)\n"
        "try:\n"
        "    if sys.argv[1] == 'run':\n"
        "        exp.run(out=sys.argv[2])\n"
        "    else:\n"
        "        exp.compare(['ilnn', 'pd-ilc'])\n"
        "    print(json.dumps({'interrupted': False}))\n"
        "except KeyboardInterrupt as e:\n"
        "    r = e.result\n"
        "    done = {k: v.summary['trials_run'] for k, v in r.items()} if isinstance(r, dict) else r.summary['trials_run']\n"
        "    print(json.dumps({'interrupted': True, 'done': done}))\n"
    )
    for mode in ("run", "compare"):
        p = subprocess.Popen([sys.executable, str(script), mode, str(out)], stdout=subprocess.PIPE, text=True,
                             cwd=os.getcwd())
        assert p.stdout.readline().strip() == "ready"
        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        got = json.loads(p.communicate(timeout=60)[0].strip().splitlines()[-1])
        assert got["interrupted"] is True, (mode, got)
        if mode == "compare":
            assert "ilnn" in got["done"], got
    # The folder resumes from its checkpoint to the errors of a run that never stopped.
    resumed = ilnn.resume(out)
    whole = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 150}).run()
    assert len(resumed.errors) == 150 and resumed.errors.tolist() == whole.errors.tolist()
    assert resumed.saved_to is not None


def test_experiments_and_results_pickle_and_copy():
    import copy
    import pickle

    exp = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 2})
    twin = pickle.loads(pickle.dumps(exp))
    assert repr(twin) == repr(exp) and twin.trials == 2
    r = exp.run()
    for back in (pickle.loads(pickle.dumps(r)), copy.deepcopy(r)):
        assert back.summary == r.summary and np.array_equal(back.errors, r.errors)
        assert np.array_equal(back.traces[0]["q"], r.traces[0]["q"]) and back.state == r.state
    assert np.array_equal(twin.run().errors, r.errors), "the copy runs the same experiment"


def test_an_experiment_from_a_dict_runs_as_its_file_does():
    try:
        import tomllib
    except ImportError:  # CPython 3.10: pytest's own TOML reader
        import tomli as tomllib

    with open("examples/two_link.toml", "rb") as f:
        config = tomllib.load(f)
    # The file's relative paths resolve against its folder; the dict's against `base`.
    a = ilnn.Experiment.from_dict(config, base="examples", overrides={"trials": 3})
    b = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 3})
    assert a.run().errors.tolist() == b.run().errors.tolist()
    assert repr(a) == "Experiment(<dict>, base='examples', trials=3)"
    assert pickle.loads(pickle.dumps(a)).run().errors.tolist() == b.run().errors.tolist()
    config["controller"] = {"gamma": [-1.0]}
    with pytest.raises(ilnn.ConfigError) as e:
        ilnn.Experiment.from_dict(config, base="examples")
    assert e.value.key == "controller.gamma"


def test_a_pickle_carries_the_experiments_content_and_refuses_a_changed_model(tmp_path, monkeypatch):
    import shutil

    here = tmp_path / "exp"
    (here / "models").mkdir(parents=True)
    shutil.copy("models/two_link_arm.xml", here / "models" / "arm.xml")
    text = open("examples/two_link.toml").read().replace("../models/two_link_arm.xml", "models/arm.xml")
    (here / "e.toml").write_text(text)
    monkeypatch.chdir(here)
    exp = ilnn.Experiment.from_toml("e.toml", overrides={"trials": 2})
    ctl = ilnn.Ilnn.from_experiment("e.toml")
    pickled, pickled_ctl = pickle.dumps(exp), pickle.dumps(ctl)
    before = exp.run().errors
    # The file edited (another goal): the pickle is the experiment as it was, not the file as it is now.
    (here / "e.toml").write_text(text.replace("goal = [1.0, -0.8]", "goal = [0.1, -0.1]"))
    assert ilnn.Experiment.from_toml("e.toml", overrides={"trials": 2}).run().errors.tolist() != before.tolist()
    # Unpickled from another folder: the same experiment, the same controller.
    monkeypatch.chdir(tmp_path)
    assert pickle.loads(pickled).run().errors.tolist() == before.tolist()
    twin = pickle.loads(pickled_ctl)
    assert np.array_equal(twin.q_des, ctl.q_des) and twin.control(5, ctl.x0).tolist() == ctl.control(5, ctl.x0).tolist()
    # The model changed: refused by name, for the experiment and for its controller.
    model = here / "models" / "arm.xml"
    model.write_text(model.read_text().replace("<mujoco", "<mujoco><!-- edited -->", 1).replace("<mujoco><!-- edited -->", "<!-- edited --><mujoco", 1))
    for blob in (pickled, pickled_ctl):
        with pytest.raises(ilnn.ConfigError, match=r"plant\.model: .*arm\.xml` is not the model this experiment was pickled with") as e:
            pickle.loads(blob)
        assert e.value.key == "plant.model"


def test_a_run_reports_through_logging_warnings_and_an_on_trial_callback_that_can_stop_it(caplog):
    import logging
    import warnings

    exp = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 6})
    rows = []
    with caplog.at_level(logging.INFO, logger="ilnn"):
        r = exp.run(on_trial=lambda row: rows.append(row) or len(rows) < 3)
    # Stopped by the callback after its third trial, as Ctrl-C stops a run: the run so far, marked.
    assert [row["trial"] for row in rows] == [0, 1, 2] and len(r.errors) == 3 and r.summary["interrupted"]
    assert [row["max_abs_error"] for row in rows] == r.errors.tolist()
    logged = [rec.getMessage() for rec in caplog.records if rec.name == "ilnn"]
    assert len(logged) == 4 and logged[1].startswith("trial 0: max error"), logged
    # An exception in the callback stops the run and is raised with the run so far.
    def fail(row):
        raise LookupError("stop here")
    with pytest.raises(LookupError, match="stop here") as e:
        exp.run(on_trial=fail)
    assert len(e.value.result.errors) == 1
    # A run that warns (the deadzone far too narrow for a 1-trial run is not a warning; gains beyond the
    # sample-rate margin are): each of the summary's warnings through warnings.warn as ilnn.RunWarning.
    bad = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 2, "controller.gamma": [1e9]},
                                    allow_unstable=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = bad.run()
    issued = [str(w.message) for w in caught if issubclass(w.category, ilnn.RunWarning)]
    assert issued and issued == r.summary["warnings"], (issued, r.summary["warnings"])
    assert all(w.filename == __file__ for w in caught if issubclass(w.category, ilnn.RunWarning))


def test_the_trials_are_a_structured_array_and_a_dataframe_where_pandas_is():
    r = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 3}).run()
    t = r.trials
    assert t.dtype.names[:5] == ("trial", "horizon", "completed", "max_abs_error", "rms_error"), t.dtype
    assert t.shape == (3,) and t["trial"].tolist() == [0, 1, 2] and t[2]["trial"] == 2
    assert np.array_equal(t.max_abs_error, r.errors) and t.dtype["completed"] == np.bool_
    try:
        import pandas
    except ImportError:
        with pytest.raises(ImportError, match="pip install pandas"):
            r.to_pandas()
    else:
        frame = r.to_pandas()
        assert isinstance(frame, pandas.DataFrame) and list(frame.columns) == list(t.dtype.names)
        assert frame["max_abs_error"].tolist() == r.errors.tolist()


def test_iterating_over_a_runs_trials_steps_it_and_leaving_the_loop_stops_it(tmp_path):
    import threading

    exp = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 5})
    full = exp.run()
    rows = list(ilnn.iter_trials(exp))
    assert [r["trial"] for r in rows] == [0, 1, 2, 3, 4]
    assert [r["max_abs_error"] for r in rows] == full.errors.tolist()
    seen = []
    for row in ilnn.iter_trials(exp, out=tmp_path / "run"):
        seen.append(row["trial"])
        if row["trial"] == 1:
            break
    assert seen == [0, 1] and not [t for t in threading.enumerate() if t.name == "ilnn.iter_trials"]
    # The saving run stopped after trial 1, its folder written as an interrupted run's.
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["trials_run"] == 2 and summary["interrupted"] is True
    # A run that cannot start raises in the loop.
    with pytest.raises(FileExistsError):
        next(ilnn.iter_trials(exp, out=tmp_path / "run"))
