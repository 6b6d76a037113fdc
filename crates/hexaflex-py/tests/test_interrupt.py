"""Long calls release the GIL; Ctrl-C (SIGINT) interrupts them at once and stops the
computation (the library's cancellation request, polled by its long loops)."""

import signal
import subprocess
import sys
import threading
import time

import pytest

import hexaflex

# Python turns SIGINT into KeyboardInterrupt only when SIGINT was not ignored at its start, and
# a shell without job control starts background commands with SIGINT ignored (a CI script run
# with `&`): every test here installs Python's own handler first, as an interactive session has.
LONG_SWEEP = """
import signal, sys, hexaflex
signal.signal(signal.SIGINT, signal.default_int_handler)
m = hexaflex.Model.paper_case()
print("started", flush=True)
try:
    m.sweep(["legs.youngs_modulus=60e9:80e9:400", "platform.mass=8:12:400"])
    print("finished")
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(3)
"""


@pytest.fixture(autouse=True)
def python_handles_sigint():
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_interrupts_a_long_sweep():
    p = subprocess.Popen([sys.executable, "-c", LONG_SWEEP], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.0)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    assert p.returncode == 3 and out.strip() == "interrupted", out
    # The 160 000-point sweep takes far longer; the interrupt is seen within its 50 ms poll.
    assert time.monotonic() - sent < 5.0


def test_the_gil_is_released_during_a_long_call():
    # Another Python thread keeps running while the main thread waits for a Monte Carlo run.
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=tick)
    t.start()
    started = time.monotonic()
    hexaflex.Model.paper_case().montecarlo(1_000_000, seed=1, threads=1)
    elapsed = time.monotonic() - started
    done.set()
    t.join()
    during = [x for x in ticks if started < x < started + elapsed]
    assert elapsed > 0.2, "the run was too short to tell"
    assert len(during) > 0.3 * elapsed / 0.01


def test_too_many_samples_are_refused():
    with pytest.raises(hexaflex.ModelError, match="samples: at most"):
        hexaflex.Model.paper_case().montecarlo(10**9)


@pytest.mark.parametrize(
    "name,call",
    [
        ("montecarlo", lambda m: m.montecarlo(10_000_000, seed=3, threads=1)),
        ("sweep", lambda m: m.sweep(["legs.youngs_modulus=60e9:80e9:400", "platform.mass=8:12:400"])),
        ("verify", lambda m: m.verify(input="fx", integrator="rk4", steps_per_period=3000.0, duration=3.0)),
        ("validate", lambda m: m.validate(steps_per_period=3000.0)),
    ],
)
def test_ctrl_c_stops_the_computation_and_the_next_call_runs(name, call):
    m = hexaflex.Model.paper_case()
    signalled = time.monotonic() + 0.5
    timer = threading.Timer(0.5, signal.raise_signal, (signal.SIGINT,))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call(m)
        raised = time.monotonic()
    finally:
        timer.cancel()
    assert raised - signalled < 3.0, f"{name}: KeyboardInterrupt after {raised - signalled:.1f} s"
    # The computation stopped: the process is idle afterwards (an abandoned computation would
    # keep a core busy, 0.6 CPU seconds over 0.6 s).
    cpu = time.process_time()
    time.sleep(0.6)
    assert time.process_time() - cpu < 0.15, f"{name} runs on after KeyboardInterrupt"
    # The cancellation was withdrawn: the next call runs to its end.
    assert m.montecarlo(1000, seed=3, threads=1).frequencies_hz.shape == (1000, 6)
