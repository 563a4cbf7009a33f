"""The kernels run without the GIL, Ctrl-C stops a run cleanly, and a controller written
in Python holds its target."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import threading
import time

import rutgrid
from conftest import ADAPTER, ROOT, SMALL, XIA


def test_the_gil_is_released_while_the_kernels_run(small_scene):
    """A Python thread runs while ``step`` works. Its spin rate inside ``step`` is set
    against its own rate while the main thread sleeps (which releases the GIL), not against
    a clock. On a fast machine or a busy one the two rates move together. Holding the GIL
    would leave it with only the switch interval's few handoffs, a rate near 0."""
    small_scene.set("terrain.cell_m", 0.02)  # slower steps, so each call lasts
    sim = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    count = 0
    stop = threading.Event()

    def spin():
        nonlocal count
        while not stop.is_set():
            count += 1

    worker = threading.Thread(target=spin)
    worker.start()
    try:
        time.sleep(0.05)
        in_step, t_step = 0, 0.0
        while t_step < 0.3:
            c0, t0 = count, time.perf_counter()
            taken = sim.step(20)
            t_step += time.perf_counter() - t0
            in_step += count - c0
            if taken == 0:
                break
        c0, t0 = count, time.perf_counter()
        time.sleep(t_step)
        t_sleep = time.perf_counter() - t0
        in_sleep = count - c0
    finally:
        stop.set()
        worker.join()
    assert t_step > 0.05 and in_sleep > 0, (t_step, in_sleep)
    ratio = (in_step / t_step) / (in_sleep / t_sleep)
    assert ratio > 0.2, f"{in_step} loops in {t_step:.2f} s of step against {in_sleep} in {t_sleep:.2f} s of sleep"


def test_keyboard_interrupt_stops_a_run_cleanly(tmp_path):
    """Ctrl-C is never lost, whenever it arrives (issue 39, class 15): pending before
    ``run`` is called, while the simulation is being built, and at several moments of the
    run (sent once the run has reached a simulated time, not after a wall-clock delay, so a
    busy machine changes nothing but how long the test takes). Each time the run stops
    before its end with KeyboardInterrupt and the simulation steps on. The script installs
    Python's own SIGINT handler first: started with SIGINT ignored (the suite run in the
    background) Python has none, and the signal is dropped before rutgrid sees it."""
    script = tmp_path / "interrupt.py"
    script.write_text(textwrap.dedent(f"""
        import os, signal, threading, time
        # Ctrl-C as an interactive interpreter has it. A process started with SIGINT
        # ignored (a suite launched in the background: `&` in a script, nohup, some CI
        # runners) passes that on, and Python then installs no handler: every signal below
        # was lost that way, the cause of this test's failures "under load".
        signal.signal(signal.SIGINT, signal.default_int_handler)
        import rutgrid
        s = rutgrid.Scene.load({str(XIA)!r})
        s.update({{"terrain.cell_m": 0.04}})   # 45 s of run: far past every moment below
        kill = lambda: os.kill(os.getpid(), signal.SIGINT)

        def stopped(sim, what):
            assert not sim.finished, what
            assert sim.step(1) == 1, what
            t = sim.t
            assert sim.step(5) == 5 and sim.status == "ok", what
            assert abs(sim.t - (t + 5 * sim.dt_s)) < 1e-6, what
            print(f"INTERRUPTED {{what}} at t = {{t:.3f}} s")

        # Pending before the run starts.
        sim = rutgrid.Simulation(s, adapter={ADAPTER!r})
        try:
            kill()
            sim.run(progress=False)
            print("NOT INTERRUPTED before")
        except KeyboardInterrupt:
            stopped(sim, "before")
        # While the simulation is built (a call into the library).
        sim = None
        try:
            kill()
            sim = rutgrid.Simulation(s, adapter={ADAPTER!r})
            sim.run(progress=False)
            print("NOT INTERRUPTED building")
        except KeyboardInterrupt:
            print("INTERRUPTED building")
        # At simulated moments of the run: settling, t = 0, and on.
        for at in [-3.9, 0.0, 1.0]:
            sim = rutgrid.Simulation(s, adapter={ADAPTER!r})
            def watch():
                while sim.t < at:
                    time.sleep(0.002)
                kill()
            threading.Thread(target=watch, daemon=True).start()
            try:
                sim.run(progress=False)
                print(f"NOT INTERRUPTED at {{at}}")
            except KeyboardInterrupt:
                assert sim.t >= at
                stopped(sim, f"at {{at}}")
    """))
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "NOT INTERRUPTED" not in p.stdout, p.stdout
    for what in ["before", "building", "at -3.9", "at 0.0", "at 1.0"]:
        assert f"INTERRUPTED {what}" in p.stdout, p.stdout


def test_the_slip_controller_holds_its_target():
    p = subprocess.run(
        [sys.executable, str(ROOT / "examples/python/slip_controller.py"), "--target", "0.05",
         "--band", "0.005", "--cell", "0.04", "--duration", "8", "--adapter", ADAPTER],
        capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    held = float(p.stdout.split("slip held at ")[1].split()[0])
    assert abs(held - 0.05) <= 0.005, p.stdout
    # Without the controller the scene's schedule runs at 1–6 % slip: the band is the
    # controller's doing, not the scene's.
    assert "vx" in p.stdout


def test_drive_override_takes_effect_and_clears(small_scene):
    a = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    b = rutgrid.Simulation(small_scene, adapter=ADAPTER)
    # Settle (1 s) and 0.5 s of the schedule's ramp, then about double the right side.
    a.step(375)
    b.step(375)
    b.set_drive(right_dps=250.0)
    a.step(50)
    b.step(50)
    sa, sb = a.state["tracks"], b.state["tracks"]
    # The heavy four-track chassis hardly yaws in 0.2 s: the right tracks spin (slip).
    for t in ["front_right", "rear_right"]:
        assert sb[t]["slip"] > 0.3 > sa[t]["slip"], (t, sb[t]["slip"], sa[t]["slip"])
    for t in ["front_left", "rear_left"]:
        assert sb[t]["slip"] < 0.2, (t, sb[t]["slip"])
    b.clear_drive()
    b.step(100)
    assert b.state["tracks"]["front_right"]["slip"] < 0.2
