"""Moved import paths still import (CHANGELOG.md, "moved import paths"): the old name gives the module at its
new home, only when it is imported, and a real module of the old name would win."""

from __future__ import annotations

import subprocess
import sys


def test_the_old_bag_process_path_has_its_old_names() -> None:
    import seated_occupant.analysis.bag_process as old
    from seated_occupant.analysis import bag_process
    from seated_occupant.offline import bag_process as new
    from seated_occupant.offline import files

    assert bag_process is old
    for name in ("ProcessOptions", "ProcessResult", "choose_topic", "live_settings", "occupant_provenance",
                 "process_bag"):
        assert getattr(old, name) is getattr(new, name)
    for name in ("OWNED_NAMES", "PLOT_FILES", "REPORT_FILE", "output_name", "owned_names"):
        assert getattr(old, name) is getattr(files, name)
    assert sorted(old.__all__) == sorted(["OWNED_NAMES", "PLOT_FILES", "REPORT_FILE", "ProcessOptions",
                                          "ProcessResult", "choose_topic", "live_settings", "occupant_provenance",
                                          "output_name", "owned_names", "process_bag", "process_recording"])


def test_a_fleet_processor_named_by_the_old_path_loads() -> None:
    from seated_occupant.fleet.adapter import load_processor

    assert callable(load_processor("seated_occupant.analysis.bag_process:process_recording"))


def test_the_analysis_package_stays_light_until_the_old_path_is_imported() -> None:
    code = ("import sys\nimport seated_occupant.analysis.provenance\n"
            "assert 'seated_occupant.offline.bag_process' not in sys.modules and 'numba' not in sys.modules\n"
            "import seated_occupant.analysis.bag_process as old\n"
            "assert old.__name__ == 'seated_occupant.analysis._bag_process_compat', old.__name__\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def test_the_synthetic_data_and_bag_sth_old_paths_give_the_modules_at_their_new_homes() -> None:
    import importlib

    moves = {"seated_occupant.io.signals": "seated_occupant.synthetic.signals",
             "seated_occupant.io.roads": "seated_occupant.synthetic.roads",
             "seated_occupant.io.synthetic_sensors": "seated_occupant.synthetic.sensors",
             "seated_occupant.io.synthetic_bag": "seated_occupant.synthetic.bag",
             "seated_occupant.io.bag_sth": "seated_occupant.analysis.bag_sth"}
    for old, new in moves.items():
        assert importlib.import_module(old) is importlib.import_module(new), old
    from seated_occupant.io import roads, signals
    from seated_occupant.io.synthetic_bag import DEFAULT_START_NS, ImuModel, write_signal_bag
    from seated_occupant.synthetic import bag, imu

    assert signals.FloorSignal.__module__ == "seated_occupant.synthetic.signals" and roads.MAX_GD0_M3 > 0
    assert (ImuModel, write_signal_bag, DEFAULT_START_NS) == (imu.ImuModel, bag.write_signal_bag, bag.DEFAULT_START_NS)


def test_the_codec_modules_import_by_their_old_io_paths() -> None:
    import seated_occupant.io.cdr as old_cdr
    import seated_occupant.io.emission_cdr as old_emission
    from seated_occupant.codec import acceleration, cdr
    from seated_occupant.io import accel_reader
    from seated_occupant.live import emission_cdr

    assert old_cdr is cdr and old_emission is emission_cdr
    assert old_cdr.fixed_layout is cdr.fixed_layout and old_emission.EmissionEncoder is emission_cdr.EmissionEncoder
    assert accel_reader.ACCELERATION_FIELDS is acceleration.ACCELERATION_FIELDS
