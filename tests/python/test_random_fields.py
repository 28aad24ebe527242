"""field = random: `covsim fields` writes the fields a training run draws
(the same seed, the same fields: each file's cells are the field the
training episode of that number names by its CRC-32), the files read back
as field files, nothing already there is replaced, bad input exits 2 naming
the key or option."""

import subprocess
import zlib

from conftest import BUILD, EXPERIMENTS, REPO, covtrain, read_raw

COVSIM = BUILD / "bin" / "covsim"


def random_ini(tmp_path, extra=""):
    """Experiment 1 with field = random and the improved method, short."""
    text = (EXPERIMENTS / "exp1-baseline.ini").read_text()
    text = text.replace("field = fields/foi-0.csv", "field = random")
    text = text.replace("episodes = 500", "episodes = 40")
    text = text.replace("reward = global", "reward = global\nmethod = improved")
    p = tmp_path / "random.ini"
    p.write_text(text + extra)
    return p


def covsim(*args, cwd=REPO):
    return subprocess.run([str(COVSIM), *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=60)


def read_csv(path):
    rows = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    return [[int(v) for v in ln.split(",")] for ln in rows]


def crc(cells):
    return zlib.crc32(bytes(v for row in cells for v in row))


def test_fields_are_the_training_episodes(tmp_path):
    ini = random_ini(tmp_path)
    out = tmp_path / "fields"
    r = covsim("fields", ini, "--count", 40, "--seed", 7, "--out", out)
    assert r.returncode == 0, r.stderr
    files = sorted(out.glob("field-*.csv"))
    assert [f.name for f in files] == [f"field-{k:04d}.csv" for k in range(1, 41)]
    run = covtrain(ini, tmp_path / "run", "--seed", 7)
    eps, evs = read_raw(run / "log.lcm")
    assert len(eps) == 40 and evs
    distinct = set()
    for k, f in enumerate(files):
        cells = read_csv(f)
        assert len(cells) == 7 and all(len(row) == 7 for row in cells)
        assert f.read_text().startswith(f"# episode {k} of ")
        # the training episode k names its field's CRC, and counts its cells
        assert eps[k].foi_name == f"random-{crc(cells):08x}"
        assert eps[k].foi_cells == sum(map(sum, cells))
        distinct.add(eps[k].foi_name)
    assert len(distinct) > 30
    # the run message (the log's first event) says the field is random
    import lcm
    from cov import run_t
    runs = [run_t.decode(ev.data) for ev in lcm.EventLog(str(run / "log.lcm"), "r")
            if ev.channel == "COV_RUN"]
    assert len(runs) == 1
    assert "\nfield = random\n" in runs[0].config_ini
    assert "\n[fields]\nparts_min = 1\nparts_max = 2\n" in runs[0].config_ini
    assert list(runs[0].field_name) == ["random"] and list(runs[0].foi_cells) == [0]
    # another seed, other fields; the same seed, the same files
    again = tmp_path / "again"
    assert covsim("fields", ini, "--count", 40, "--seed", 7, "--out", again).returncode == 0
    other = tmp_path / "other"
    assert covsim("fields", ini, "--count", 40, "--seed", 8, "--out", other).returncode == 0
    for f in files:
        assert (again / f.name).read_text() == f.read_text()
    assert any((other / f.name).read_text() != f.read_text() for f in files)
    # a file reads back as a field: covsim check and a training run take it
    ck = covsim("check", ini, "--field", files[0], "--starts", 10)
    assert ck.returncode == 0, ck.stderr
    assert "field: field-0001" in ck.stdout


def test_fields_never_replaced(tmp_path):
    ini = random_ini(tmp_path)
    out = tmp_path / "fields"
    out.mkdir()
    (out / "field-0003.csv").write_text("keep\n")
    r = covsim("fields", ini, "--count", 5, "--out", out)
    assert r.returncode == 2
    assert "field-0003.csv: already exists" in r.stderr
    assert (out / "field-0003.csv").read_text() == "keep\n"
    assert sorted(p.name for p in out.iterdir()) == ["field-0003.csv"]
    f = tmp_path / "file"
    f.write_text("x")
    r = covsim("fields", ini, "--count", 1, "--out", f)
    assert r.returncode == 2 and "not a directory" in r.stderr


def test_fields_cli(tmp_path):
    ini = random_ini(tmp_path)
    r = covsim("fields", "--help")
    assert r.returncode == 0 and "--count N" in r.stdout and "--out DIR" in r.stdout
    assert covsim("fields", "--version").returncode == 0
    for args, msg in [(("--count", 2, "--out", tmp_path / "a", "--bogus"), "--bogus"),
                      (("--out", tmp_path / "b"), "--count"),
                      (("--count", 2), "--out"),
                      (("--count", 0, "--out", tmp_path / "c"), "--count"),
                      (("--count", "x", "--out", tmp_path / "c"), "--count")]:
        r = covsim("fields", ini, *args)
        assert r.returncode == 2, (args, r.stderr)
        assert msg in r.stderr, (args, r.stderr)
    # a configuration without a random field
    r = covsim("fields", EXPERIMENTS / "exp1-baseline.ini", "--count", 2, "--out",
               tmp_path / "d")
    assert r.returncode == 2 and "no field is random" in r.stderr
    # --field random on a configuration of a field file
    r = covsim("fields", EXPERIMENTS / "exp1-baseline.ini", "--field", "random", "--count", 2,
               "--out", tmp_path / "e")
    assert r.returncode == 0, r.stderr
    assert len(list((tmp_path / "e").glob("field-*.csv"))) == 2


def test_config_errors_name_the_key(tmp_path):
    cases = [
        ("\n[fields]\nparts_max = 3\n", "[fields] parts_max: 3 is above [world] drones = 2"),
        ("\n[fields]\nparts_min = 2\nparts_max = 1\n", "[fields] parts_min: 2 is above"),
        ("\n[fields]\naltitude_max = 4\n", "[fields] altitude_max: 4 is above the highest altitude"),
        ("\n[fields]\naltitude_min = 3\naltitude_max = 2\n", "[fields] altitude_min: 3 is above"),
        ("\n[fields]\nparts = 2\n", "unknown key 'parts' in section [fields]"),
        ("\n[fields]\nparts_min = x\n", "[fields] parts_min: 'x' is not an integer"),
    ]
    for extra, msg in cases:
        ini = random_ini(tmp_path, extra)
        r = covsim("check", ini, "--starts", 1)
        assert r.returncode == 2, (extra, r.stdout)
        assert msg in r.stderr, (extra, r.stderr)
        assert "random.ini:" in r.stderr, r.stderr
    # [fields] without a random field
    text = (EXPERIMENTS / "exp1-baseline.ini").read_text().replace(
        "fields/foi-0.csv", str(EXPERIMENTS / "fields" / "foi-0.csv"))
    p = tmp_path / "fixed.ini"
    p.write_text(text + "\n[fields]\nparts_min = 1\n")
    r = covsim("check", p)
    assert r.returncode == 2 and "[fields] parts_min: no field is random" in r.stderr
    # a team whose footprints cannot fit: 2 drones on 2 x 2 at 60 degrees, altitude 1
    # sees 3 x 3 (clipped: the whole grid)
    q = tmp_path / "tight.ini"
    q.write_text(random_ini(tmp_path).read_text().replace("size_x = 7", "size_x = 2")
                 .replace("size_y = 7", "size_y = 2").replace("fov_deg = 30", "fov_deg = 60"))
    r = covsim("check", q)
    assert r.returncode == 2, r.stdout
    assert "no random field for 2 drones on 2 x 2" in r.stderr, r.stderr
    # --field random on the command line is checked like the file's
    r = covsim("check", EXPERIMENTS / "exp1-baseline.ini", "--field", "random", "--set",
               "fields.parts_max=5")
    assert r.returncode == 2 and "command line (fields.parts_max)" in r.stderr, r.stderr


def test_check_random(tmp_path):
    r = covsim("check", random_ini(tmp_path))
    assert r.returncode == 0, r.stderr
    assert "field: random" in r.stdout and "oracle: per field, an exact distance table" \
        in r.stdout


def test_resume_and_mismatch(tmp_path):
    """covtrain --resume of a random-field run equals the uninterrupted run;
    a checkpoint of another kind of field is refused, saying which."""
    ini = random_ini(tmp_path)
    whole = covtrain(ini, tmp_path / "whole", "--episodes", 60, "--checkpoint-every", 0)
    half = covtrain(ini, tmp_path / "half", "--episodes", 30, "--checkpoint-every", 0)
    rest = covtrain(ini, tmp_path / "rest", "--episodes", 60, "--resume",
                    half / "theta.ckpt")
    assert (rest / "theta.ckpt").read_bytes() == (whole / "theta.ckpt").read_bytes()
    eps_w, _ = read_raw(whole / "log.lcm")
    eps_r, _ = read_raw(rest / "log.lcm")
    for k in range(30, 60):
        assert eps_r[k].foi_name == eps_w[k].foi_name
        assert eps_r[k].encode() == eps_w[k].encode()
    # resumed on a field file, or with other [fields]: refused, naming both
    for args, want in [(("--field", EXPERIMENTS / "fields" / "foi-0.csv"),
                        "the checkpoint's is field = random, parts 1 .. 2, altitudes 1 .. 3; "
                        "the configuration's is a field file's cells"),
                       (("--set", "fields.parts_max=1"),
                        "the configuration's is field = random, parts 1 .. 1")]:
        r = subprocess.run([str(BUILD / "bin" / "covtrain"), str(ini), "--out",
                            str(tmp_path / "bad"), "--quiet", "--force", "--episodes", "60",
                            "--resume", str(half / "theta.ckpt"), *map(str, args)],
                           cwd=REPO, capture_output=True, text=True, timeout=60)
        assert r.returncode != 0
        assert "trained on another field of interest (world.field)" in r.stderr, r.stderr
        assert want in r.stderr, r.stderr
