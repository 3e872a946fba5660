"""100 renders leave neither Python objects (tracemalloc) nor native memory (RSS) behind."""
import gc
import os
import tracemalloc

import strata

SETTINGS = dict(width=128, height=128, spp=1)
RENDERS = 100


def resident_bytes():
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def render_and_touch(scene):
    image = strata.render(scene, **SETTINGS)
    return image.rgb.sum() + image.variance.sum() + len(image.metadata)


def test_renders_do_not_leak():
    scene = strata.load("cornell-box")
    for _ in range(5):  # the thread pool, the allocator's arenas, the module's first calls
        render_and_touch(scene)
    gc.collect()

    # What one render leaves while its image lives: the pixels and variances (native), and the
    # Python objects of the image, its views and its metadata (traced).
    tracemalloc.start()
    before_one = tracemalloc.get_traced_memory()[0]
    image = strata.render(scene, **SETTINGS)
    views = (image.rgb, image.variance, image.metadata)
    python_bytes = tracemalloc.get_traced_memory()[0] - before_one
    native_bytes = views[0].nbytes + views[1].nbytes
    del image, views
    gc.collect()

    traced_before, rss_before = tracemalloc.get_traced_memory()[0], resident_bytes()
    for _ in range(RENDERS):
        render_and_touch(scene)
    gc.collect()
    traced_growth = tracemalloc.get_traced_memory()[0] - traced_before
    rss_growth = resident_bytes() - rss_before
    tracemalloc.stop()
    # A leak of a tenth of what each render leaves would grow by RENDERS / 10 renders' worth.
    print(f"traced growth {traced_growth} B (one render {python_bytes} B), resident growth "
          f"{rss_growth} B (one render {native_bytes} B)")
    assert python_bytes > 0 and native_bytes > 0
    assert traced_growth < RENDERS / 10 * python_bytes, (traced_growth, python_bytes)
    assert rss_growth < RENDERS / 10 * native_bytes, (rss_growth, native_bytes)
