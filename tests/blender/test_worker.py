# The interactive path's machinery without a window: the modal operator runs operators.Job.run
# in a worker thread and polls it from a timer; Esc sets Job.cancel, which the progress
# callback returns as False.  Background Blender has no event loop for a modal operator, so
# this drives the same Job object by hand: the solve runs in a thread while the main thread
# keeps running Python (the library releases the GIL), progress arrives from the worker thread,
# cancelling raises hqd.Cancelled, and nothing is written to the mesh by a Job.  The worker is
# held in its first progress call (a sleep) so the checks do not depend on the solver's speed.

import os
import sys
import threading
import time
import types

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

addon = common.load_addon()
hqd = addon.native.module
checks = common.Checks()


def held(job, seconds):
    """Holds the worker `seconds` in its first progress call (sleeping, so without the GIL):
    the checks below must not depend on how fast the solver is."""
    inner = job.progress
    first = []

    def progress(stage, fraction):
        if not first:
            first.append(threading.get_ident())
            time.sleep(seconds)
        return inner(stage, fraction)
    job.progress = progress
    return job


def options(**kw):
    base = dict(loop_source='SELECTED', auto_mode='handles', uv_name="HQD", overwrite=False,
                mark_seams=False, diffusion='three-step', tolerance=1e-7, max_moves=0)
    base.update(kw)
    return types.SimpleNamespace(**base)


def torus():
    common.clear_scene()
    obj = common.quad_torus(48, 12)
    common.edit_mode(obj)
    bpy.ops.mesh.select_all(action='DESELECT')
    return obj


def runs_in_a_thread():
    obj = torus()
    before = common.snapshot(obj)
    job = held(addon.operators.Job(obj, options()), 0.5)
    threads = set()
    inner = job.progress

    def progress(stage, fraction):
        threads.add(threading.get_ident())
        return inner(stage, fraction)

    job.progress = progress
    worker = threading.Thread(target=job.run)
    worker.start()
    ticks = 0
    seen = []
    while worker.is_alive():       # what the modal timer does, without the 0.1 s sleep
        ticks += 1
        seen.append(job.overall())
        time.sleep(0.001)
    worker.join()
    assert seen == sorted(seen), "the progress bar went backwards"
    # The library starts stages again (pole repair passes, Auto's redo): the bar waits.
    inner("stage3", 0.9)
    top = job.overall()
    inner("stage1", 0.1)
    assert job.overall() == top, (job.overall(), top)
    # The pole relief's rerun ("rerun stage3") fills the same spans (read as a stage of its
    # own, the whole bar, it would reach 1.0 here), and the header says why.
    inner("rerun stage3", 1.0)
    assert job.overall() == top, (job.overall(), top)
    assert addon.operators._stage_name("rerun stage3") == "rerun with lower weights: diffusion, step 3 of 3"
    assert job.exception is None, job.exception
    assert job.result is not None and job.result.corner_uv_unit.shape == (2 * len(obj.data.polygons), 3, 2)
    assert threads and threading.get_ident() not in threads, "progress came from the main thread"
    assert ticks > 10, "the main thread did not run during the solve (%d ticks)" % ticks
    assert 0.0 <= job.overall() <= 1.0
    common.assert_same(before, common.snapshot(obj))


def cancel():
    obj = torus()
    before = common.snapshot(obj)
    job = held(addon.operators.Job(obj, options()), 1.0)
    worker = threading.Thread(target=job.run)
    worker.start()
    time.sleep(0.2)                   # the worker is in its first progress call
    assert worker.is_alive()
    job.cancel = True                 # Esc in the modal operator
    worker.join(30)
    assert not worker.is_alive()
    assert isinstance(job.exception, hqd.Cancelled), repr(job.exception)
    message, kind = addon.operators._error_of(job)
    assert kind == "cancelled" and "cancelled" in message
    common.assert_same(before, common.snapshot(obj))


def job_validates_before_solving():
    obj = torus()
    common.object_mode()
    obj.data.uv_layers.new(name="HQD")
    common.edit_mode(obj)
    try:
        addon.operators.Job(obj, options())
    except addon.operators.UserError as ex:
        assert "already has a UV map" in str(ex)
    else:
        raise AssertionError("an existing UV map was accepted")


checks.run("the solve runs in a worker thread", runs_in_a_thread)
checks.run("cancel from the progress callback", cancel)
checks.run("a Job checks the output before solving", job_validates_before_solving)
checks.finish()
