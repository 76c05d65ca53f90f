"""Campaign replay on a local Dask cluster of 2 workers: one worker is killed mid-line and the
campaign still completes, every line exactly once and bit-identical to a direct replay; bad
input fails its line only; a re-run finds everything complete; manifests are checked."""
import json
import os
import re
import signal
import threading
import time

import numpy as np
import pytest

import brdf_lwir as brdf
from brdf_lwir import campaign
from conftest import FOV_DEG, make_line, run_tool

LINE_SHAPE = (48, 32)  # lines, pixels of each synthetic flight line
GOOD = ["L01", "L02", "L03", "L04", "L05"]
PRODUCTS = ("emission", "temperature", "glint", "lambertian_delta", "glint_mask", "flags")


@pytest.fixture(scope="module")
def cluster():
    from dask.distributed import Client, LocalCluster
    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = Client(c)
    yield c, client
    client.close()
    c.close()


@pytest.fixture(scope="module")
def flight(tmp_path_factory, table, sun_t0, lut_path):
    """Five good lines and one whose cube does not match its header (bad input)."""
    d = tmp_path_factory.mktemp("campaign")
    for k, name in enumerate(GOOD):
        make_line(str(d), name, *LINE_SHAPE, seed=100 + k, t0_utc_s=sun_t0 + 60.0 * k,
                  wavelength_um=table.center_um, fwhm_um=table.fwhm_um)
    make_line(str(d), "BAD", *LINE_SHAPE, seed=99, t0_utc_s=sun_t0,
              wavelength_um=table.center_um, fwhm_um=table.fwhm_um)
    with open(d / "BAD.bil", "r+b") as f:
        f.truncate(1000)  # shorter than the header says: refused with the byte counts
    manifest = d / "campaign.toml"
    lines = "".join(f'[[line]]\nname = "{n}"\ncube = "{n}.hdr"\nnav = "{n}_nav.txt"\n\n'
                    for n in GOOD[:3] + ["BAD"] + GOOD[3:])
    manifest.write_text(
        f'[campaign]\nname = "test-survey"\nout_dir = "out"\nretries = 1\nvalidate = true\n\n'
        f'[defaults]\nlut = "{lut_path}"\nfov_deg = {FOV_DEG}\nmaterial = "matte-paint"\n\n'
        + lines)
    return d, manifest


def attempt_rows(out):
    try:
        with open(out / ".attempts.log") as f:
            return [r.strip().split(",") for r in f if r.strip()]
    except FileNotFoundError:
        return []


def test_campaign_completes_despite_a_killed_worker(cluster, flight, lut_path):
    c, client = cluster
    d, manifest = flight
    out = d / "out"
    pids = set(client.run(os.getpid).values())
    assert len(pids) == 2
    box = {}
    runner = threading.Thread(
        target=lambda: box.update(summary=campaign.run_campaign(manifest, client=client)))
    runner.start()
    # Kill (SIGKILL, no clean-up possible) the worker process of the first line that has
    # started and not finished: it dies mid-line.
    killed = None
    deadline = time.monotonic() + 60
    while killed is None and runner.is_alive() and time.monotonic() < deadline:
        for name, attempt, host, pid, t in attempt_rows(out):
            if int(pid) in pids and not (out / name).exists() and name != "BAD":
                os.kill(int(pid), signal.SIGKILL)
                killed = name
                break
        time.sleep(0.002)
    runner.join(timeout=150)
    assert not runner.is_alive(), "campaign did not finish"
    assert killed is not None, "no line was seen in progress"
    s = box["summary"]
    by_name = {r["name"]: r for r in s["line_results"]}

    # Complete and correct: every good line processed, once, into its own directory.
    assert s["lines"] == 6 and s["done"] == 5 and s["failed"] == 1
    assert sorted(os.listdir(out)) == sorted(
        GOOD + [".attempts.log", ".staging", "campaign.json", "campaign.csv"])
    assert os.listdir(out / ".staging") == []
    assert by_name[killed]["attempts_started"] == 2 and s["abandoned_attempts"] >= 1
    for name in GOOD:
        r = by_name[name]
        assert r["status"] == "done", r
        assert r["replay"]["lines"] == LINE_SHAPE[0]
        v = r["validation"]
        assert v["passed"] and v["compared"] == LINE_SHAPE[0] * LINE_SHAPE[1] * 3
        assert 0 <= v["worst_bt_K"] <= v["budget_bt_K"] and r["samples_per_s"] > 0
        assert json.load(open(out / name / "line.json"))["attempt"] == r["attempt"]
    # Bad input fails its line at once (not retried) with the reader's message.
    bad = by_name["BAD"]
    assert bad["status"] == "failed" and not bad["retryable"]
    assert bad["attempts_started"] == 1 and "BAD.bil" in bad["error"]

    # Bit-identical to a direct replay of the same line (host::replay in this process).
    name = killed
    ref = brdf.replay(str(d / f"{name}.hdr"), lut_path, nav=str(d / f"{name}_nav.txt"),
                      fov_deg=FOV_DEG, material="matte-paint", out_dir=str(d / "ref"),
                      prefix=name, pictures=False)
    assert ref["lines"] == LINE_SHAPE[0]
    for product in PRODUCTS:
        a = (out / name / f"{name}_{product}.bil").read_bytes()
        b = (d / "ref" / f"{name}_{product}.bil").read_bytes()
        assert a == b, product

    # The summary files agree with the returned summary.
    saved = json.load(open(out / "campaign.json"))
    assert saved["done"] == 5 and len(open(out / "campaign.csv").read().splitlines()) == 7

    # A second run processes nothing: every good line is found complete.
    before = len(attempt_rows(out))
    again = campaign.run_campaign(manifest, client=client)
    assert again["done"] == 0 and again["complete_before"] == 5 and again["failed"] == 1
    assert len(attempt_rows(out)) == before + 1  # only BAD was tried again (and failed)


def test_command_line_with_a_scheduler_address_and_a_csv_manifest(cluster, flight, lut_path,
                                                                 capsys):
    c, _ = cluster
    d, _ = flight
    manifest = d / "replay_only.csv"
    manifest.write_text("# two lines, replay only\nname,cube,nav,lut,fov_deg,material\n" +
                        "".join(f"{n},{n}.hdr,{n}_nav.txt,{lut_path},{FOV_DEG},matte-paint\n"
                                for n in GOOD[:2]))
    status = campaign.main([str(manifest), "--scheduler", c.scheduler_address,
                            "--out", str(d / "csv_out"), "--no-validate", "--quiet"])
    text = capsys.readouterr().out
    assert status == 0, text
    assert "2 processed" in text and re.search(r"pixel-band samples, [0-9.]+ [Mk] samples/s", text)
    s = json.load(open(d / "csv_out" / "campaign.json"))
    assert s["workers"] >= 1 and s["done"] == 2 and not s["validate"]
    assert all(r["validation"] is None for r in s["line_results"])
    # Each line's products are those of a direct replay of it (host::replay in this process),
    # byte for byte: the remote workers ran the same code on the same inputs.
    for n in GOOD[:2]:
        brdf.replay(str(d / f"{n}.hdr"), lut_path, nav=str(d / f"{n}_nav.txt"), fov_deg=FOV_DEG,
                    material="matte-paint", out_dir=str(d / "csv_ref"), prefix=n, pictures=False)
        for product in PRODUCTS:
            a = (d / "csv_out" / n / f"{n}_{product}.bil").read_bytes()
            assert a == (d / "csv_ref" / f"{n}_{product}.bil").read_bytes(), (n, product)
        a = (d / "csv_out" / n / f"{n}_temperature.bil").read_bytes()
        assert np.frombuffer(a, "<f4").size == LINE_SHAPE[0] * LINE_SHAPE[1] * 3


@pytest.mark.parametrize("text, message", [
    ('[[line]]\nname = "a"\ncube = "a.hdr"\nnav = "n"\n', "missing key 'lut'"),
    ('[[line]]\nname = "a"\ncube = "a.hdr"\nnav = "n"\nlut = "t"\ncolour = 1\n',
     "unknown key 'colour'"),
    ('[[line]]\nname = "a"\ncube = "c"\nlut = "t"\n', "exactly one of 'nav' and 'geometry'"),
    ('[[line]]\nname = "a/b"\ncube = "c"\nlut = "t"\nnav = "n"\n', "name 'a/b' must be"),
    ('[defaults]\nlut = "t"\nnav = "n"\n[[line]]\nname = "a"\ncube = "c"\n'
     '[[line]]\nname = "a"\ncube = "d"\n', "line name 'a' is given twice"),
    ('[campaign]\nretries = "two"\n[[line]]\nname = "a"\ncube = "c"\nlut = "t"\nnav = "n"\n',
     "key 'retries' = 'two' must be an integer"),
    ('[[line]]\nname = "a"\ncube = "c"\nlut = "t"\nnav = "n"\nfov_deg = "wide"\n',
     "[[line]] 1: key 'fov_deg' = 'wide' must be a number"),
    ('[[line]]\nname = "a"\ncube = "c"\nlut = "t"\nnav = "n"\nfov_deg = nan\n',
     "key 'fov_deg' = nan must be a finite number"),
    ('[campaign]\nname = "x"\n', "no flight lines"),
])
def test_manifest_errors(tmp_path, text, message):
    path = tmp_path / "m.toml"
    path.write_text(text)
    with pytest.raises(campaign.ManifestError, match=re.escape(message)):
        campaign.read_manifest(str(path))


def test_csv_manifest_paths_are_relative_to_it(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("name,cube,nav,lut,flip_across_track\n# comment\nx1,c/x1.hdr,x1.nav,t.lut,true\n")
    options, lines = campaign.read_manifest(str(path))
    assert options == {}
    assert lines == [{"name": "x1", "cube": str(tmp_path / "c" / "x1.hdr"),
                      "nav": str(tmp_path / "x1.nav"), "lut": str(tmp_path / "t.lut"),
                      "flip_across_track": True}]
    path.write_text("name,cube,nav,lut,max_lines\nx1,c,n,t,12\n")
    assert campaign.read_manifest(str(path))[1][0]["max_lines"] == 12
    path.write_text("name,cube,nav,lut,max_lines\nx1,c,n,t,1.5\n")
    with pytest.raises(campaign.ManifestError,
                       match=r"m.csv:2: key 'max_lines' = '1.5' must be an integer"):
        campaign.read_manifest(str(path))
    path.write_text("name,cube,nav,lut\nx1,c,n\n")
    with pytest.raises(campaign.ManifestError, match=r"m.csv:2: 3 fields, the header has 4"):
        campaign.read_manifest(str(path))


def test_brdf_campaign_runs_the_python_entry_point(tmp_path):
    # `brdf campaign` hands its arguments to `python3 -m brdf_lwir.campaign` from the build tree.
    status, out, err = run_tool("campaign", "--help")
    assert status == 0, err
    assert out.startswith("usage: brdf campaign") and "--scheduler" in out
    bad = tmp_path / "m.toml"
    bad.write_text('[campaign]\nname = "x"\n')
    status, out, err = run_tool("campaign", bad)
    assert status == 2 and err.strip() == f"brdf campaign: {bad}: no flight lines"
