"""The GIL is released while rendering, and Ctrl-C stops a render after the tiles in flight."""
import _thread
import os
import signal
import threading
import time

import pytest

import strata

LONG = dict(width=32, height=32, spp=1 << 20, sampler="independent")  # hours, unless stopped


def test_another_thread_runs_while_rendering():
    ticks, done = [], threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        image = strata.render("cornell-box", width=64, height=64, spp=64)
        end = time.monotonic()
    finally:
        done.set()
        thread.join()
    # The render's own time ends where the call returned; a render that held the GIL would leave
    # no tick inside it.
    start = end - image.seconds
    assert any(start < t < end for t in ticks)


@pytest.mark.parametrize("interrupt", [_thread.interrupt_main,
                                       lambda: os.kill(os.getpid(), signal.SIGINT)])
def test_ctrl_c_stops_the_render_and_keeps_its_image(interrupt):
    timer = threading.Timer(0.3, interrupt)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            strata.render("cornell-box", **LONG)
    finally:
        timer.cancel()
    assert isinstance(e.value, strata.RenderInterrupted)
    image = e.value.image
    assert image.metadata["interrupted"] == "true"
    assert image.metadata["spp_requested"] == LONG["spp"] > image.spp
    assert image.rgb.shape == (32, 32, 3)
    # The module is usable again, and a render after it is not interrupted.
    assert strata.render("cornell-box", width=8, height=8, spp=1).metadata["interrupted"] == "false"
