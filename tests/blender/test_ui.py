# The interactive path in a real (virtual) window: run under Xvfb as
#     xvfb-run -a blender --factory-startup --enable-event-simulate -P test_ui.py -- BUILD_DIR
# (ctest does this when xvfb-run is installed).  Timers drive the steps; events are simulated
# with Window.event_simulate.  Checked:
#   - invoke() starts the modal operator (RUNNING_MODAL), the solve runs in a thread while the
#     main loop keeps running, and it finishes with the results written;
#   - keys pressed during the solve do not reach the mesh (A = select all is swallowed);
#   - Esc cancels: a warning, the mesh exactly as before;
#   - the sidebar panel, its loop list (with loops) and the Solver sub-panel draw without
#     error (shown in the Item tab for the test, since a script cannot switch the sidebar's
#     tab in 3.4).
# The worker is held 4 s in its first progress call so that the events arrive during the
# solve whatever the solver's speed.  The script ends Blender with os._exit(status): a UI
# session ignores --python-exit-code for errors raised later in timers.

import os
import shutil
import sys
import time
import traceback

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

if bpy.app.background:
    print("test_ui.py needs a window: run it under xvfb-run without -b")
    os._exit(1)

bpy.context.preferences.view.show_splash = False   # it would take the simulated events
addon = common.load_addon()
tmp = common.tmpdir()
state = {"failed": [], "drawn": set(), "ticks": 0}

# Hold the worker thread for 4 s in its first progress call (sleeping, so without the GIL):
# the events below must arrive while a solve runs, however fast the solver is.
_progress = addon.operators.Job.progress


def _held_progress(self, stage, fraction):
    if not getattr(self, "_held", False):
        self._held = True
        time.sleep(4.0)
    return _progress(self, stage, fraction)


addon.operators.Job.progress = _held_progress


def fail(name):
    traceback.print_exc()
    state["failed"].append(name)
    print("FAIL %s" % name, flush=True)


def view3d():
    win = bpy.context.window_manager.windows[0]
    area = [a for a in win.screen.areas if a.type == 'VIEW_3D'][0]
    region = [r for r in area.regions if r.type == 'WINDOW'][0]
    return win, area, region


# Record the panels' draw calls (and any error in them).
def recording(cls):
    original = cls.draw

    def draw(self, context):
        try:
            original(self, context)
            state["drawn"].add(cls.__name__)
        except Exception:
            fail("draw %s" % cls.__name__)
    return draw


def recording_item(cls):
    original = cls.draw_item

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname,
                  index=0, flt_flag=0):
        try:
            original(self, context, layout, data, item, icon, active_data, active_propname,
                     index, flt_flag)
            state["drawn"].add(cls.__name__)
        except Exception:
            fail("draw %s" % cls.__name__)
    return draw_item


for cls in (addon.panels.HQD_PT_solver, addon.panels.HQD_PT_main, addon.panels.HQD_UL_loops):
    bpy.utils.unregister_class(cls)
addon.panels.HQD_UL_loops.draw_item = recording_item(addon.panels.HQD_UL_loops)
bpy.utils.register_class(addon.panels.HQD_UL_loops)
for cls in (addon.panels.HQD_PT_main, addon.panels.HQD_PT_solver):
    cls.bl_category = "Item"
    cls.bl_options = set()          # the Solver sub-panel open, so that it draws
    cls.draw = recording(cls)
    bpy.utils.register_class(cls)


def run_steps(steps):
    """Runs generator-based steps from a timer: each yield returns the delay to the next."""
    gen = steps()

    def tick():
        state["ticks"] += 1            # one main-loop timer call
        try:
            return next(gen)
        except StopIteration:
            finish()
        except Exception:
            fail("steps")
            finish()
        return None
    bpy.app.timers.register(tick, first_interval=0.5)


def finish():
    missing = {"HQD_PT_main", "HQD_PT_solver", "HQD_UL_loops"} - state["drawn"]
    if missing:
        state["failed"].append("panels not drawn: %s" % sorted(missing))
    print("FAILED: %s" % state["failed"] if state["failed"] else "all checks passed", flush=True)
    common.cleanup(keep=bool(state["failed"]))
    # os._exit skips Blender's own exit, which would remove its session temp folder.
    shutil.rmtree(bpy.app.tempdir, ignore_errors=True)
    os._exit(1 if state["failed"] else 0)


def wait_for_result(name, timeout=120):
    t0 = time.time()
    while name not in addon.operators.LAST_RUN and time.time() - t0 < timeout:
        yield 0.05
    assert name in addon.operators.LAST_RUN, "no result after %d s" % timeout


def steps():
    win, area, region = view3d()
    area.spaces[0].show_region_ui = True
    common.clear_scene()
    obj = common.generated_surface(2, 10, tmp)
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.object.mode_set(mode='EDIT')
        bpy.ops.mesh.select_all(action='DESELECT')
    yield 0.3

    # 0. The simulated "A" reaches the mesh when nothing runs (so that 1. means something).
    x, y = area.x + area.width // 3, area.y + area.height // 2
    print("---- simulated events reach the viewport", flush=True)
    try:
        win.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
        win.event_simulate(type='A', value='PRESS', x=x, y=y)
        win.event_simulate(type='A', value='RELEASE', x=x, y=y)
        yield 0.3
        with common.reading(obj) as me:
            assert all(e.select for e in me.edges), "the simulated A did not select all"
        with bpy.context.temp_override(window=win, area=area, region=region):
            bpy.ops.mesh.select_all(action='DESELECT')
        print("ok   simulated events reach the viewport", flush=True)
    except Exception:
        fail("simulated events reach the viewport")
    yield 0.2

    # 1. A modal run to the end; "A" pressed meanwhile must not select anything.
    print("---- modal run", flush=True)
    try:
        addon.operators.LAST_RUN.clear()
        with bpy.context.temp_override(window=win, area=area, region=region):
            ret = bpy.ops.hqd.parameterize('INVOKE_DEFAULT')
        assert ret == {'RUNNING_MODAL'}, ret
        ticks0 = state["ticks"]
        yield 0.2
        win.event_simulate(type='MOUSEMOVE', value='NOTHING', x=x, y=y)
        win.event_simulate(type='A', value='PRESS', x=x, y=y)
        win.event_simulate(type='A', value='RELEASE', x=x, y=y)
        for delay in wait_for_result(obj.name):
            yield delay
        ticks = state["ticks"] - ticks0
        last = addon.operators.LAST_RUN[obj.name]
        assert last["ok"], last
        # A blocked main loop would see the result at its first timer call after the solve;
        # a software-rendered window (Xvfb) manages a few calls per second.
        assert ticks >= 3, "the main loop stalled during the solve (%d ticks)" % ticks
        with common.reading(obj) as me:
            assert not any(e.select for e in me.edges), "a key reached the mesh during the solve"
            assert "HQD" in me.uv_layers and obj.vertex_groups.get("HQD_zeros") is not None
        print("ok   modal run (%d main-loop ticks during the solve)" % ticks, flush=True)
    except Exception:
        fail("modal run")

    # 2. Esc cancels and leaves the mesh as it was.
    print("---- Esc cancels", flush=True)
    try:
        before = common.snapshot(obj)
        addon.operators.LAST_RUN.clear()
        with bpy.context.temp_override(window=win, area=area, region=region):
            ret = bpy.ops.hqd.parameterize('INVOKE_DEFAULT', uv_name="HQD2")
        assert ret == {'RUNNING_MODAL'}, ret
        yield 0.3
        win.event_simulate(type='ESC', value='PRESS', x=x, y=y)
        win.event_simulate(type='ESC', value='RELEASE', x=x, y=y)
        for delay in wait_for_result(obj.name):
            yield delay
        last = addon.operators.LAST_RUN[obj.name]
        assert not last["ok"] and last["kind"] == "cancelled", last
        common.assert_same(before, common.snapshot(obj))
        print("ok   Esc cancels", flush=True)
    except Exception:
        fail("Esc cancels")

    # 3. Panels drawn, with loops in the list (the sidebar redraws on its own).
    with bpy.context.temp_override(window=win, area=area, region=region):
        assert bpy.ops.hqd.select_automatic_loops() == {'FINISHED'}
    assert len(obj.hqd_loops) == 2
    area.tag_redraw()
    for _ in range(20):
        if {"HQD_PT_main", "HQD_PT_solver", "HQD_UL_loops"} <= state["drawn"]:
            break
        yield 0.1
    yield 1.0                       # let the panels settle (Blender animates their size)
    path = os.path.join(tmp, "ui.png")
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.screen.screenshot(filepath=path)
    print("screenshot: %s" % path, flush=True)


run_steps(steps)
