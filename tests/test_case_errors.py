"""Bad case files: a one-paragraph message naming the file, the key, the value and what is
allowed, exit code 2, no traceback."""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import VALIDATION

GOOD = (VALIDATION / "dambreak" / "case.toml").read_text()


BLOCK = (VALIDATION / "resting_block" / "case.toml").read_text()
CHANNEL = (VALIDATION / "short_channel" / "case.toml").read_text()


def edit(old: str, new: str, base: str = GOOD) -> str:
    assert old in base, old
    return base.replace(old, new, 1)


def edit_block(old: str, new: str) -> str:
    return edit(old, new, BLOCK)


BAD = {
    "negative time step": (edit("time_step = 5.0e-5", "time_step = -5.0e-5"), "numerics.time_step", "greater than 0"),
    "a value with a newline, shown on one line": (
        edit("end_time = 1.0", 'end_time = "1.0\\n2.0"'),
        "case.end_time",
        '"1.0\\n2.0": must be a number',
    ),
    "time step as text": (
        edit("time_step = 5.0e-5", 'time_step = "fast"'),
        "numerics.time_step",
        "must be a number (a TOML float or integer)",
    ),
    "Courant limit": (edit("time_step = 5.0e-5", "time_step = 5.0e-4"), "numerics.time_step", "Courant"),
    "unknown key": (edit("sound_speed = 15.0", "sound_speed = 15.0\nsound_sped = 3"), "fluid.sound_sped", "unknown key"),
    "unknown section": (GOOD + "\n[extra]\na = 1\n", "extra", "unknown key"),
    "re smaller than l0": (edit("influence_radius = 0.0105", "influence_radius = 0.004"), "numerics.influence_radius", "larger than"),
    "zero spacing": (edit("particle_spacing = 0.005", "particle_spacing = 0.0"), "numerics.particle_spacing", "greater than 0"),
    "negative density": (edit("density = 1000.0", "density = -1000.0"), "fluid.density", "greater than 0"),
    "unknown gradient model": (
        edit('pressure_gradient = "symmetric"', 'pressure_gradient = "sph"'),
        "numerics.pressure_gradient",
        "koshizuka",
    ),
    "well-balanced gradient with the paper's weight": (
        edit('pressure_gradient = "symmetric"', 'pressure_gradient = "well_balanced"'),
        "numerics.pressure_gradient",
        'needs numerics.weight = "wendland"',
    ),
    "shifting without the well-balanced gradient": (
        edit('pressure_gradient = "symmetric"', 'pressure_gradient = "symmetric"\nparticle_shifting = "fickian"'),
        "numerics.particle_shifting",
        'needs numerics.pressure_gradient = "well_balanced"',
    ),
    "absorber as long as the tank": (
        GOOD + '\n[[geometry.absorbers]]\nend = "left"\nlength = 0.73\n',
        "geometry.absorbers[0].length",
        "must be shorter than the tank",
    ),
    "absorber at no end": (
        GOOD + '\n[[geometry.absorbers]]\nend = "top"\nlength = 0.1\n',
        "geometry.absorbers[0].end",
        "'left' or 'right'",
    ),
    "absorber in a channel": (
        CHANNEL + '\n[[geometry.absorbers]]\nend = "left"\nlength = 0.1\n',
        "geometry.absorbers",
        "apply to a tank only",
    ),
    "negative slip filter": (
        edit_block("release_time = 0.5", "release_time = 0.5\nslip_filter_time = -0.02"),
        "blocks[0].slip_filter_time",
        "greater than or equal to 0",
    ),
    "water outside the tank": (edit("x = [0.0, 0.146]", "x = [0.0, 0.9]"), "geometry.water[0].x", "inside the tank"),
    "reversed interval": (edit("x = [0.0, 0.146]", "x = [0.146, 0.0]"), "geometry.water[0].x", "low < high"),
    "tank not a multiple of l0": (edit("x = [0.0, 0.73]", "x = [0.0, 0.7312]"), "geometry.tank.x", "whole number"),
    "missing end time": (edit("end_time = 1.0", ""), "case.end_time", "required"),
    "unknown measurement": (edit('"height",', '"depth",'), "output.measurements[1]", "front_x"),
    "gravity of one component": (edit("gravity = [0.0, -9.81]", "gravity = [-9.81]"), "fluid.gravity", "2 items"),
    "frame interval below the step": (edit("frame_interval = 0.05", "frame_interval = 1e-6"), "output.frame_interval", "at least"),
    "TOML syntax": (edit("end_time = 1.0", "end_time = = 1.0"), "", "not valid TOML"),
    "empty file": ("", "", "empty"),
    "kinetic above static friction": (
        edit_block("kinetic_friction = 0.5", "kinetic_friction = 0.7"),
        "blocks[0].kinetic_friction",
        "must not exceed",
    ),
    "block below the bed": (edit_block("centroid = [0.15, 0.0275]", "centroid = [0.15, 0.01]"), "blocks[0].centroid", "inside the tank"),
    "block outside the tank": (
        edit_block("centroid = [0.15, 0.0275]", "centroid = [0.29, 0.0275]"),
        "blocks[0].centroid",
        "inside the tank",
    ),
    "block far above the tank": (edit_block("centroid = [0.15, 0.0275]", "centroid = [0.15, 27.5]"), "blocks[0].centroid", "below y ="),
    "block size not a multiple of l0": (edit_block("length = 0.06 ", "length = 0.062"), "blocks[0].length", "whole number"),
    "negative block density": (edit_block("density = 2300.0", "density = -2300.0"), "blocks[0].density", "greater than 0"),
    "unknown normal-force model": (
        edit_block("release_time = 0.5", 'release_time = 0.5\nnormal_force = "measured"'),
        "blocks[0].normal_force",
        "submerged_weight",
    ),
    "level surface in a tank": (
        edit("y = [0.0, 0.292]", "y = [0.0, 0.292]\nlevel_surface = true"),
        "geometry.water[0].level_surface",
        "only in a channel",
    ),
    "water started moving in a tank": (
        edit("y = [0.0, 0.292]", "y = [0.0, 0.292]\nvelocity = [0.1, 0.0]"),
        "geometry.water[0].velocity",
        "only in a channel",
    ),
    "channel water started moving and settled at rest": (
        CHANNEL.replace("particle_spacing = 0.005", 'particle_spacing = 0.005\ninitial_state = "hydrostatic"')
        + "\n[[geometry.water]]\nx = [0.0, 0.3]\ny = [0.0, 0.03]\nvelocity = [0.5, 0.0]\n",
        "geometry.water[0].velocity",
        "needs numerics.initial_state = 'lattice'",
    ),
    "a gauge outside the tank": (
        GOOD + '\n[[output.gauges]]\nname = "H1"\nx = 0.9\n',
        "output.gauges[0].x",
        "must lie within [0.0, 0.73] m (tank)",
    ),
    "a gauge's name with a space": (
        GOOD + '\n[[output.gauges]]\nname = "gauge 1"\nx = 0.3\n',
        "output.gauges[0].name",
        "should match pattern",
    ),
    "two probes of one name": (
        GOOD + '\n[[output.probes]]\nname = "P"\npoint = [0.73, 0.01]\n\n[[output.probes]]\nname = "P"\npoint = [0.73, 0.02]\n',
        "output.probes[1].name",
        "must differ from the other probes' names",
    ),
    "a probe outside the tank": (
        GOOD + '\n[[output.probes]]\nname = "P"\npoint = [0.8, 0.01]\n',
        "output.probes[0].point",
        "must lie in the tank",
    ),
    "channel water past the end": (
        CHANNEL + "\n[[geometry.water]]\nx = [0.0, 0.9]\ny = [0.0, 0.03]\n",
        "geometry.water[0].x",
        "within [0, 0.6]",
    ),
    "channel water below the bed": (
        CHANNEL + "\n[[geometry.water]]\nx = [0.0, 0.3]\ny = [-0.01, 0.03]\n",
        "geometry.water[0].y",
        "below the bed's lowest point",
    ),
    "profile not from the inlet": (
        CHANNEL.replace("sink_depth = 0.1", "sink_depth = 0.1\nprofile = [[0.1, 0.0], [0.6, 0.0]]"),
        "geometry.channel.profile",
        "the first [0.0, 0.0]",
    ),
    "profile short of the overfall": (
        CHANNEL.replace("sink_depth = 0.1", "sink_depth = 0.1\nprofile = [[0.0, 0.0], [0.5, 0.0]]"),
        "geometry.channel.profile",
        "must end at s = geometry.channel.length",
    ),
    "profile going upstream": (
        CHANNEL.replace("sink_depth = 0.1", "sink_depth = 0.1\nprofile = [[0.0, 0.0], [0.3, 0.0], [0.25, -0.05], [0.6, -0.05]]"),
        "geometry.channel.profile[2]",
        "must not go upstream",
    ),
    "a block thinner than a spacing": (edit_block("height = 0.035", "height = 1e-300"), "blocks[0].height", "at least one"),
    "a huge particle spacing": (
        CHANNEL.replace("particle_spacing = 0.005", "particle_spacing = 1e300"),
        "geometry.channel.inflow_depth",
        "at least one particle spacing",
    ),
    "profile above the back wall": (
        CHANNEL.replace("sink_depth = 0.1", "sink_depth = 0.1\nprofile = [[0.0, 0.0], [0.3, 0.0], [0.3, 2.0], [0.6, 2.0]]"),
        "geometry.channel.profile[2]",
        "rises above the back wall's top",
    ),
    "profile off the lattice": (
        CHANNEL.replace("sink_depth = 0.1", "sink_depth = 0.1\nprofile = [[0.0, 0.0], [0.3, 0.0], [0.3, -0.0512], [0.6, -0.0512]]"),
        "geometry.channel.profile[2]",
        "on the particles' lattice",
    ),
    "sill height on a free overfall": (
        CHANNEL.replace("sink_depth = 0.1", "sink_depth = 0.1\nsill_height = 0.02"),
        "geometry.channel.sill_height",
        'applies only with outlet = "sill"',
    ),
    "sill without its length": (
        CHANNEL.replace("sink_depth = 0.1", 'sink_depth = 0.1\noutlet = "sill"\nsill_height = 0.02'),
        "geometry.channel.sill_length",
        'is needed with outlet = "sill"',
    ),
    "sill as long as the bed": (
        CHANNEL.replace("sink_depth = 0.1", 'sink_depth = 0.1\noutlet = "sill"\nsill_height = 0.02\nsill_length = 0.6'),
        "geometry.channel.sill_length",
        "shorter than the bed",
    ),
    "sill off the lattice": (
        CHANNEL.replace("sink_depth = 0.1", 'sink_depth = 0.1\noutlet = "sill"\nsill_height = 0.0212\nsill_length = 0.05'),
        "geometry.channel.sill_height",
        "whole number of particle spacings",
    ),
    "sill above the back wall": (
        CHANNEL.replace("sink_depth = 0.1", 'sink_depth = 0.1\noutlet = "sill"\nsill_height = 0.3\nsill_length = 0.05'),
        "geometry.channel.sill_height",
        "rises above the back wall's top",
    ),
    "sill's face off the lattice on a sloped profile": (
        CHANNEL.replace(
            "sink_depth = 0.1",
            'sink_depth = 0.1\noutlet = "sill"\nsill_height = 0.02\nsill_length = 0.05\nprofile = [[0.0, 0.0], [0.3, 0.0], [0.6, -0.04]]',
        ),
        "geometry.channel.sill_length",
        "off the particles' lattice",
    ),
    "overlapping blocks": (
        BLOCK + "\n[[blocks]]\nlength = 0.06\nheight = 0.035\ncentroid = [0.17, 0.0275]\n",
        "blocks[1].centroid",
        "overlaps blocks[0]",
    ),
    "time step NaN": (edit("time_step = 5.0e-5", "time_step = nan"), "numerics.time_step", "finite"),
    "infinite end time": (edit("end_time = 1.0", "end_time = inf"), "case.end_time", "finite"),
    "negative end time": (edit("end_time = 1.0", "end_time = -1.0"), "case.end_time", "greater than 0"),
    "negative viscosity": (
        edit("kinematic_viscosity = 1.0e-6", "kinematic_viscosity = -1.0e-6"),
        "fluid.kinematic_viscosity",
        "greater than or equal to 0",
    ),
    "zero sound speed": (edit("sound_speed = 15.0", "sound_speed = 0.0"), "fluid.sound_speed", "greater than 0"),
    "density as text": (edit("density = 1000.0", 'density = "water"'), "fluid.density", "must be a number (a TOML float or integer)"),
    "collision distance past the spacing": (
        edit("particle_spacing = 0.005", "particle_spacing = 0.005\ncollision_distance = 0.006"),
        "numerics.collision_distance",
        "smaller than",
    ),
    "restitution above 1": (
        edit("particle_spacing = 0.005", "particle_spacing = 0.005\ncollision_restitution = 1.5"),
        "numerics.collision_restitution",
        "less than or equal to 1",
    ),
    "re above 5 l0": (edit("influence_radius = 0.0105", "influence_radius = 0.03"), "numerics.influence_radius", "at most 5"),
    "tank of one spacing": (edit("x = [0.0, 0.73]", "x = [0.0, 0.005]"), "geometry.tank.x", "at least 2"),
    "three gravity components": (edit("gravity = [0.0, -9.81]", "gravity = [0.0, -9.81, 0.0]"), "fluid.gravity", "at most 2 items"),
    "gravity as text": (
        edit("gravity = [0.0, -9.81]", 'gravity = [0.0, "down"]'),
        "fluid.gravity[1]",
        "must be a number (a TOML float or integer)",
    ),
    "water block of three values": (edit("x = [0.0, 0.146]", "x = [0.0, 0.1, 0.146]"), "geometry.water[0].x", "at most 2 items"),
    "water as a table, not an array of tables": (edit("[[geometry.water]]", "[geometry.water]"), "geometry.water", "must be an array"),
    "both tank and channel": (GOOD + "\n[geometry.channel]\nlength = 1.0\nslope = 0.01\ndischarge = 0.01\n", "geometry", "exactly one of"),
    "neither tank nor channel": (
        edit(
            "[geometry.tank]\nx = [0.0, 0.73]               # m (5a)\n"
            "y = [0.0, 0.70]               # m (high enough for the run-up on the far wall)",
            "",
        ),
        "geometry",
        "exactly one of",
    ),
    "[case] as an array of tables": (edit("[case]", "[[case]]"), "case", "must be a table, not an array"),
    "series interval past the end": (
        edit("series_interval = 0.005", "series_interval = 2.0"),
        "output.series_interval",
        "at most case.end_time",
    ),
    "profile window reversed": (
        edit("series_interval = 0.005", "series_interval = 0.005\nprofile_window = [0.5, 0.2]"),
        "output.profile_window",
        "start < end",
    ),
    "channel measurement in a tank": (edit('"front_x", ', '"discharge_out", "front_x", '), "output.measurements", "only in a channel"),
    "a billion steps": (edit("end_time = 1.0", "end_time = 1.0e6"), "case.end_time", "1e9 steps"),
    "zero checkpoint interval": (
        edit("frame_interval = 0.05", "frame_interval = 0.05\ncheckpoint_interval = 0.0"),
        "output.checkpoint_interval",
        "greater than 0",
    ),
    "case name with a path": (edit('name = "dambreak"', 'name = "../../x"'), "case.name", "pattern"),
    "duplicate key (TOML)": (edit("end_time = 1.0", "end_time = 1.0\nend_time = 2.0"), "", "not valid TOML"),
    "infinite block angle": (edit_block("release_time = 0.5", "release_time = 0.5\nangle = inf"), "blocks[0].angle", "finite"),
    "negative release time": (
        edit_block("release_time = 0.5", "release_time = -0.5"),
        "blocks[0].release_time",
        "greater than or equal to 0",
    ),
    "negative static friction": (
        edit_block("static_friction = 0.6", "static_friction = -0.6"),
        "blocks[0].static_friction",
        "greater than or equal to 0",
    ),
    "block of zero height": (edit_block("height = 0.035", "height = 0.0"), "blocks[0].height", "greater than 0"),
    "negative discharge": (edit("discharge = 0.02", "discharge = -0.02", CHANNEL), "geometry.channel.discharge", "greater than 0"),
    "inflow faster than the Courant limit": (
        edit("discharge = 0.02", "discharge = 5.0\ninflow_depth = 0.05", CHANNEL),
        "geometry.channel.discharge",
        "Courant number",
    ),
    "channel slope past 0.5": (edit("slope = 0.01", "slope = 5.0", CHANNEL), "geometry.channel.slope", "less than or equal to 0.5"),
    "zero inflow depth": (
        CHANNEL.replace("[geometry.channel]", "[geometry.channel]\ninflow_depth = 0.0"),
        "geometry.channel.inflow_depth",
        "greater than 0",
    ),
    "channel water above the back wall": (
        CHANNEL + "\n[[geometry.water]]\nx = [0.0, 0.3]\ny = [0.0, 0.5]\n",
        "geometry.water[0].y",
        "spill over the back wall",
    ),
    "block past the channel's end": (
        CHANNEL + "\n[[blocks]]\nlength = 0.04\nheight = 0.03\ncentroid = [0.9, 0.015]\n",
        "blocks[0].centroid",
        "must lie on the bed",
    ),
    "block through the bed": (
        CHANNEL + "\n[[blocks]]\nlength = 0.04\nheight = 0.03\ncentroid = [0.3, 0.0]\n",
        "blocks[0].centroid",
        "must lie on the bed",
    ),
    "tank measurement in a channel": (
        edit("measurements = [", 'measurements = ["front_x", ', CHANNEL),
        "output.measurements",
        "only in a tank",
    ),
}


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "emps.cli", "run", *args], capture_output=True, text=True)


@pytest.mark.parametrize("name", list(BAD))
def test_bad_case_gives_a_clear_message_and_exit_code_2(tmp_path, name):
    text, key, allowed = BAD[name]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    done = run_cli(str(path), "--out", str(tmp_path / "out"))
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr and "panicked" not in done.stderr
    assert str(path) in done.stderr
    assert key in done.stderr and allowed in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_binary_garbage(tmp_path):
    path = tmp_path / "garbage.toml"
    path.write_bytes(bytes(range(256)) * 4)
    done = run_cli(str(path))
    assert done.returncode == 2 and "UTF-8" in done.stderr and "Traceback" not in done.stderr


def test_a_folder_given_as_the_case_file(tmp_path):
    done = run_cli(str(tmp_path))
    assert done.returncode == 2 and "is not a file" in done.stderr and "Traceback" not in done.stderr


def test_missing_file(tmp_path):
    done = run_cli(str(tmp_path / "nope.toml"))
    assert done.returncode == 2 and "does not exist" in done.stderr and "nope.toml" in done.stderr


def test_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    done = run_cli(str(VALIDATION / "dambreak" / "case.toml"), "--out", str(blocker / "sub"))
    assert done.returncode == 2 and "cannot write" in done.stderr and "Traceback" not in done.stderr
