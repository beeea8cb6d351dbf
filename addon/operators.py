# Operators: parameterize, refresh the loop list, select automatic loops, checker preview.
#
# The contract of every operator that changes data: all reading, validation and solving come
# first; the mesh is written only at the very end, in one place (meshdata.write_results), so an
# error (self.report({'ERROR'}, ...) and {'CANCELLED'}) leaves the mesh exactly as it was.

import sys
import threading
import time

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from . import meshdata, native, preview, props

# The last run per object name, for the panel and the headless script's summary line:
# {"ok": bool, "message": str, "kind": "ok"|"input"|"solver"|"cancelled"|"internal", ...}.
LAST_RUN = {}

OPTION_NAMES = ("loop_source", "auto_mode", "uv_name", "overwrite", "mark_seams", "diffusion",
                "tolerance", "max_moves")

# Share of the progress bar per diffusion stage (the library reports a fraction per stage;
# the natural coordinates that follow report none).
_STAGE_SPAN = {"loops": (0.0, 0.05), "coarse": (0.05, 0.15), "stage1": (0.05, 0.15), "stage2": (0.15, 0.2),
               "stage3": (0.2, 0.9), "natural coordinates": (0.9, 1.0)}

# What the header says for each stage the library reports.
_STAGE_NAMES = {"loops": "finding loops", "coarse": "diffusion on the coarser mesh", "stage1": "diffusion, step 1 of 3",
                "stage2": "diffusion, step 2 of 3", "stage3": "diffusion, step 3 of 3",
                "natural coordinates": "natural coordinates", "starting": "starting"}

# Seconds between progress lines of a background run (headless.py --progress-every); < 0: none.
BACKGROUND_PROGRESS_EVERY = 5.0


class _ProgressLines:
    """One "hqd_uv: NN% <stage>" line on stderr every `every` seconds, the first after that long,
    so a short run prints none (as the CLI in a log); `every` < 0 prints nothing."""

    def __init__(self, every):
        self.every = every
        self.last = time.perf_counter()

    def __call__(self, stage, overall):
        if self.every < 0:
            return
        now = time.perf_counter()
        if now - self.last < self.every:
            return
        self.last = now
        sys.stderr.write("hqd_uv: %3.0f%%  %s\n" % (100.0 * overall, _stage_name(stage)))
        sys.stderr.flush()


def _stage_name(stage):
    if stage.startswith("rerun "):  # the pole relief's second run, with lower loop weights
        return "rerun with lower weights: " + _STAGE_NAMES.get(stage[len("rerun "):], stage[len("rerun "):])
    return _STAGE_NAMES.get(stage, stage)


_NAVIGATION_EVENTS = {'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'TRACKPADPAN',
                      'TRACKPADZOOM', 'MOUSEMOVE', 'INBETWEEN_MOUSEMOVE', 'NDOF_MOTION'}


class UserError(Exception):
    """An error to show to the user as it is (one line)."""

    def __init__(self, message, kind="input"):
        super().__init__(message)
        self.kind = kind


def _poll_native(cls):
    if native.available():
        return True
    if hasattr(cls, "poll_message_set"):
        cls.poll_message_set("HQD: " + native.error)
    return False


def _poll_mesh(cls, context):
    obj = context.active_object
    if obj is None or obj.type != 'MESH':
        if hasattr(cls, "poll_message_set"):
            cls.poll_message_set("the active object must be a mesh")
        return False
    if obj.mode not in {'EDIT', 'OBJECT'}:
        if hasattr(cls, "poll_message_set"):
            cls.poll_message_set("works in Edit Mode or Object Mode")
        return False
    return True


def _read(obj):
    """The mesh's arrays, synced with edit mode first (reading never changes the mesh)."""
    if obj.mode == 'EDIT':
        obj.update_from_editmode()
    return meshdata.MeshArrays(obj.data)


class _ObjectMode:
    """Object mode for the duration of a `with` block (foreach_set needs it), then back."""

    def __init__(self, context, obj):
        self.context, self.obj, self.was_edit = context, obj, obj.mode == 'EDIT'

    def __enter__(self):
        if self.was_edit:
            bpy.ops.object.mode_set(mode='OBJECT')
        return self

    def __exit__(self, *exc):
        if self.was_edit and self.obj.mode != 'EDIT':
            bpy.ops.object.mode_set(mode='EDIT')
        return False


def _edge_select_mode(context):
    # Edge select mode before a selection is loaded: in vertex mode Blender would also select
    # every edge between two selected vertices (chords of a loop), which is not a loop.
    context.tool_settings.mesh_select_mode = (False, True, False)


def _loops_of(arrays, source, mode='EDIT'):
    mask = arrays.edge_seam if source == 'SEAMS' else arrays.edge_select
    what = "seam" if source == 'SEAMS' else "selected"
    try:
        return meshdata.loops_from_edges(arrays, mask, what)
    except meshdata.LoopError as ex:
        message = str(ex)
        if source != 'SEAMS' and mode != 'EDIT':
            # In Object Mode the selection the loops come from is not on screen.
            message += " (the Edit Mode selection: Tab to see it)"
        raise UserError(message) from None


class Job:
    """One solve: everything the library needs, prepared in the main thread; `run` touches no
    Blender data, so it can run in a worker thread while a modal operator polls it."""

    def __init__(self, obj, op):
        hqd = native.module
        self.obj_name = obj.name
        self.uv_name = op.uv_name
        self.mark_seams = op.mark_seams
        err = meshdata.check_writable(obj, op.uv_name, op.overwrite)
        if err:
            raise UserError(err)
        arrays = _read(obj)
        if len(arrays.poly_start) == 0:
            raise UserError("the mesh has no faces")
        self.arrays = arrays
        self.signature = arrays.signature()
        self.tri = meshdata.triangulate(arrays)
        self.notice = ""
        try:
            self.loops = _loops_of(arrays, op.loop_source, obj.mode)  # Blender vertex cycles, [] = auto
        except UserError as ex:
            # In Object Mode the Edit Mode selection is not on screen, and is often not what the
            # user last saw (a new primitive's is one edge): automatic loops, and say why.
            if obj.mode == 'EDIT' or op.loop_source != 'SELECTED':
                raise
            self.loops = []
            self.notice = "HQD: automatic loops were used: %s" % ex
        if self.loops and op.loop_source == 'SEAMS' and op.mark_seams:
            # The layout's cut would replace the seams the loops are read from.
            raise UserError("Mark Seams would replace the seams the loops are read from; turn it "
                            "off, or select the loops instead (Loops: Selected)")
        self.weights = props.weights_for(obj, self.loops)
        self.source = ('AUTO' if not self.loops else op.loop_source)
        self.solver_input = meshdata.SolverInput(arrays, self.tri)
        self.kwargs = dict(
            loops=self.solver_input.loops_to_compact(self.loops) or None,
            weights=self.weights or None, auto_mode=op.auto_mode, diffusion=op.diffusion,
            tolerance=op.tolerance, max_moves=op.max_moves,
            uncut_edges=self.solver_input.uncut_edges if len(self.solver_input.uncut_edges) else None)
        self.hqd = hqd
        self.cancel = False
        self._state = ("starting", 0.0)
        self._overall = 0.0
        self.result = None
        self.exception = None
        self.warnings = []          # the result's, with Blender's vertex ids
        self.seconds = 0.0

    def progress(self, stage, fraction):
        # Called by the library from the solving thread, with the GIL held; one assignment, so
        # the main thread never reads a stage with another stage's fraction.
        self._state = (str(stage), float(fraction))
        return not self.cancel

    @property
    def stage(self):
        return self._state[0]

    @property
    def fraction(self):
        return self._state[1]

    def overall(self):
        # Never backwards: the library starts stages again (the pole repair's passes rerun the
        # rounds; Auto redoes the diffusion on the input triangulation), the bar just waits.
        stage, fraction = self._state
        # A pole relief's rerun ("rerun stage1", ...) refills the same spans; the bar waits
        # until it passes where the first run was.
        lo, hi = _STAGE_SPAN.get(stage[len("rerun "):] if stage.startswith("rerun ") else stage, (0.0, 1.0))
        self._overall = max(self._overall, lo + (hi - lo) * min(max(fraction, 0.0), 1.0))
        return self._overall

    def run(self, progress=None):
        """Solves; the result or the exception is kept for the main thread to report."""
        t = time.perf_counter()
        try:
            si = self.solver_input
            self.result = self.hqd.parameterize(si.vertices, si.triangles,
                                                progress=progress or self.progress, **self.kwargs)
            self.warnings = [si.mesh_vertex_ids(w) for w in self.result.warnings]
        except BaseException as ex:  # noqa: B036 (Ctrl-C inside the solve counts as cancel)
            self.exception = ex
        self.seconds = time.perf_counter() - t


# Where Blender has the fix for a mesh the library refuses, the message names it.
_BLENDER_FIXES = (
    ("not consistently oriented", "Mesh > Normals > Recalculate Outside"),
    ("connected components", "Mesh > Separate > By Loose Parts, or parameterize each part"),
)


def _with_fix(message, obj):
    for fragment, fix in _BLENDER_FIXES:
        if fragment in message:
            return "%s (%s)" % (message, fix)
    if "mesh is open" in message and obj is not None and any(
            m.type == 'MIRROR' for m in obj.modifiers):
        return message + " (the mesh is read without its modifiers: apply the Mirror modifier first)"
    return message


def _error_of(job, obj=None):
    """(message, kind) for a failed job."""
    hqd, ex = job.hqd, job.exception
    if isinstance(ex, (hqd.Cancelled, KeyboardInterrupt)) or job.cancel:
        return "HQD: cancelled; the mesh is unchanged", "cancelled"
    text = job.solver_input.mesh_vertex_ids(str(ex))   # the library's vertex ids made Blender's
    if isinstance(ex, (hqd.InvalidInput, hqd.TopologyError)):
        return _with_fix(text, obj), "input"
    if isinstance(ex, hqd.SolverError):
        return "the solver failed: %s" % text, "solver"
    if isinstance(ex, hqd.Error):
        return text, "solver"
    return "internal error: %s: %s" % (type(ex).__name__, ex), "internal"


class HQD_OT_parameterize(bpy.types.Operator):
    """Global conformal UVs from a holomorphic quadratic differential: loops from the selected
    edges (or seams; automatic loops when there are none), zeros as a vertex group"""
    bl_idname = "hqd.parameterize"
    bl_label = "Parameterize (Quadratic Differential)"
    bl_options = {'REGISTER', 'UNDO'}

    loop_source: EnumProperty(name="Loops", items=props.LOOP_SOURCE_ITEMS, default='SELECTED')
    auto_mode: EnumProperty(name="Automatic", items=props.AUTO_MODE_ITEMS, default='handles')
    uv_name: StringProperty(name="UV Map", default="HQD", maxlen=63)
    overwrite: BoolProperty(name="Overwrite", default=False,
                            description="Replace an existing UV map of that name")
    mark_seams: BoolProperty(name="Mark Seams", default=False,
                             description="Replace the mesh's seams by the cut of the layout")
    diffusion: EnumProperty(name="Diffusion", items=props.DIFFUSION_ITEMS, default='three-step')
    tolerance: FloatProperty(name="Tolerance", default=1e-7, min=1e-12, max=1e-2, precision=6,
                             description="Relative step tolerance of the diffusion")
    max_moves: IntProperty(name="Max Moves", default=0, min=0)

    def draw(self, context):
        # The Redo panel: Blender would show the tolerance as 0.000000 (6 decimals at most).
        layout = self.layout
        for name in OPTION_NAMES:
            if name != "tolerance":
                layout.prop(self, name)
        layout.label(text="Tolerance %.3g (the Solver panel sets it)" % self.tolerance)

    @classmethod
    def poll(cls, context):
        return _poll_native(cls) and _poll_mesh(cls, context)

    def _sync_options(self, context):
        # Options not given explicitly come from the panel's settings, so the menu entry,
        # the panel button and a script all do the same.
        settings = context.scene.hqd_settings
        for name in OPTION_NAMES:
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(settings, name))

    def _prepare(self, context):
        self._sync_options(context)
        try:
            return Job(context.active_object, self)
        except UserError as ex:
            self._fail(context.active_object, str(ex), ex.kind)
            return None

    def _fail(self, obj, message, kind):
        LAST_RUN[obj.name] = {"ok": False, "message": message, "kind": kind}
        self.report({'WARNING'} if kind == "cancelled" else {'ERROR'}, message)
        return {'CANCELLED'}

    # Synchronous: scripts, background mode, the redo panel.
    def execute(self, context):
        job = self._prepare(context)
        if job is None:
            return {'CANCELLED'}
        wm = context.window_manager
        wm.progress_begin(0.0, 1.0)
        # Blender shows no progress in background mode: lines on stderr instead.
        printer = _ProgressLines(BACKGROUND_PROGRESS_EVERY) if bpy.app.background else None

        def progress(stage, fraction):
            ok = job.progress(stage, fraction)
            overall = job.overall()
            wm.progress_update(overall)
            if printer is not None:
                printer(stage, overall)
            return ok

        try:
            job.run(progress)
        finally:
            wm.progress_end()
        return self._finish(context, job)

    # Interactive: the solve runs in a worker thread; a timer polls it; Esc cancels.
    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        job = self._prepare(context)
        if job is None:
            return {'CANCELLED'}
        self._job = job
        self._area = context.area
        self._thread = threading.Thread(target=job.run, name="hqd-parameterize", daemon=True)
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.progress_begin(0.0, 1.0)
        self._header("starting")
        wm.modal_handler_add(self)
        self._thread.start()
        return {'RUNNING_MODAL'}

    def _header(self, text):
        if self._area is not None:
            self._area.header_text_set(None if text is None else
                                       "HQD: %s (Esc to cancel)" % text)

    def _cleanup(self, context):
        wm = context.window_manager
        if getattr(self, "_timer", None) is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        self._header(None)

    def modal(self, context, event):
        job = self._job
        if event.type == 'ESC' and event.value == 'PRESS':
            job.cancel = True               # the next progress call returns False
            self._header("cancelling")
            return {'RUNNING_MODAL'}
        if event.type == 'TIMER':
            if self._thread.is_alive():
                context.window_manager.progress_update(job.overall())
                if not job.cancel:
                    stage, fraction = job._state
                    self._header("%s, %.0f%%" % (_stage_name(stage), 100.0 * fraction))
                return {'RUNNING_MODAL'}
            self._thread.join()
            self._cleanup(context)
            return self._finish(context, job)
        if event.type in _NAVIGATION_EVENTS:
            return {'PASS_THROUGH'}
        return {'RUNNING_MODAL'}          # no edits while the solve runs

    def cancel(self, context):
        # Blender ends the modal operator (file loaded, window closed): stop the worker.
        job = getattr(self, "_job", None)
        if job is not None:
            job.cancel = True
        self._cleanup(context)

    def _finish(self, context, job):
        obj = bpy.data.objects.get(job.obj_name)
        if obj is None or obj.type != 'MESH':
            self.report({'ERROR'}, "the object %s is gone; nothing was written" % job.obj_name)
            return {'CANCELLED'}
        if job.exception is not None or job.result is None:
            message, kind = _error_of(job, obj)
            return self._fail(obj, message, kind)
        if context.active_object != obj:
            return self._fail(obj, "the active object changed during the solve; nothing was "
                                   "written", "input")
        if _read(obj).signature() != job.signature:
            return self._fail(obj, "the mesh changed during the solve; nothing was written", "input")
        err = meshdata.check_writable(obj, job.uv_name, self.overwrite)
        if err:
            return self._fail(obj, err, "input")
        result = job.result
        try:
            output = meshdata.MeshOutput(job.arrays, job.tri, job.solver_input, result,
                                         job.mark_seams)
        except ValueError as ex:
            return self._fail(obj, str(ex), "solver")

        with _ObjectMode(context, obj):
            meshdata.write_results(obj, output, job.uv_name)
        if job.source != 'AUTO':
            props.set_loop_list(obj, job.loops, job.weights)

        if job.notice:
            self.report({'WARNING'}, job.notice)
        for w in job.warnings:
            self.report({'WARNING'}, "HQD: %s" % w)
        if output.diagonal_mismatch > 1e-6:
            self.report({'WARNING'}, "HQD: UVs differ by %.3g across a triangulation diagonal"
                        % output.diagonal_mismatch)
        if output.seams_missing:
            self.report({'WARNING'}, "HQD: %d cut edges are not edges of the mesh"
                        % output.seams_missing)
        if output.dropped_zeros:
            self.report({'WARNING'}, "HQD: %d zeros lie on no vertex" % output.dropped_zeros)
        sx, sy, sz = (abs(c) for c in obj.matrix_world.to_scale())  # parents' scale too
        if max(sx, sy, sz) > (1.0 + 1e-6) * min(sx, sy, sz):
            self.report({'WARNING'}, "HQD: the object has a non-uniform scale; the UVs are "
                        "conformal for the unscaled mesh (apply the scale first)")
        others = [o for o in context.selected_objects if o != obj and o.type == 'MESH']
        if others:
            self.report({'WARNING'}, "HQD: only the active object %s was parameterized, not the "
                        "%d other selected mesh object%s" % (obj.name, len(others),
                                                             "s" if len(others) > 1 else ""))
        summary = _summary(job, output)
        LAST_RUN[obj.name] = summary
        self.report({'INFO'}, summary["message"])
        return {'FINISHED'}


def _summary(job, output):
    r = job.result
    uv = r.report.get("uv", {}) if isinstance(r.report, dict) else {}
    mesh = r.report.get("mesh", {}) if isinstance(r.report, dict) else {}
    zero_index_sum = int(sum(int(i) for i in r.zero_indices))
    n_poles = len(output.pole_vertices)   # poles the diffusion left that are cone points of the map
    source = {"SELECTED": "selected", "SEAMS": "seams", "AUTO": "automatic"}[job.source]
    qc = uv.get("qc_mean")
    n_zeros = int(sum(1 for i in r.zero_indices if int(i) < 0))
    # Zeros inside faces are marked at a vertex of their face, so two can share one.
    marked = len(output.zero_vertices)
    message = "HQD: genus %s, %d loops (%s), %d zeros%s (index sum %d%s), qc mean %s, %s flipped, %.1f s" % (
        mesh.get("genus", "?"), len(r.loops), source, n_zeros,
        " and %d pole%s" % (n_poles, "" if n_poles == 1 else "s") if n_poles else "", zero_index_sum,
        "; %s marked at %d vertices" % (meshdata.ZEROS_GROUP, marked) if marked != n_zeros else "",
        "%.4g" % qc if isinstance(qc, (int, float)) else "?", uv.get("flipped_faces", "?"),
        job.seconds)
    return {"ok": True, "kind": "ok", "message": message, "genus": mesh.get("genus"),
            "loops": len(r.loops), "loop_source": source, "zeros": n_zeros,
            "poles": n_poles,
            "pole_vertices": output.pole_vertices.tolist(),
            "zero_vertices": output.zero_vertices.tolist(), "index_sum": zero_index_sum,
            "qc_mean": qc, "flipped_faces": uv.get("flipped_faces"), "seconds": job.seconds,
            "uv_name": job.uv_name, "warnings": list(job.warnings)}


class HQD_OT_refresh_loops(bpy.types.Operator):
    """Read the loops from the selected edges (or seams) into the list, keeping their weights"""
    bl_idname = "hqd.refresh_loops"
    bl_label = "Refresh Loops"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return _poll_mesh(cls, context)

    def execute(self, context):
        obj = context.active_object
        source = context.scene.hqd_settings.loop_source
        try:
            loops = _loops_of(_read(obj), source, obj.mode)
        except UserError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        props.set_loop_list(obj, loops)
        if not loops:
            self.report({'INFO'}, "HQD: no loops %s; automatic loops will be used"
                        % ("marked" if source == 'SEAMS' else "selected"))
        return {'FINISHED'}


class HQD_OT_select_automatic_loops(bpy.types.Operator):
    """Find an admissible loop system automatically and select it (or mark it as seams) so it
    can be edited"""
    bl_idname = "hqd.select_automatic_loops"
    bl_label = "Select Automatic Loops"
    bl_options = {'REGISTER', 'UNDO'}

    auto_mode: EnumProperty(name="Automatic", items=props.AUTO_MODE_ITEMS, default='handles')
    action: EnumProperty(name="Action", default='SELECT', items=[
        ('SELECT', "Select", "Select exactly the loops' edges"),
        ('SEAM', "Mark Seams", "Mark exactly the loops' edges as seams (other seams are cleared)"),
    ])

    @classmethod
    def poll(cls, context):
        return _poll_native(cls) and _poll_mesh(cls, context)

    def execute(self, context):
        obj = context.active_object
        settings = context.scene.hqd_settings
        if not self.properties.is_property_set("auto_mode"):
            self.auto_mode = settings.auto_mode
        hqd = native.module
        arrays = _read(obj)
        if len(arrays.poly_start) == 0:
            self.report({'ERROR'}, "the mesh has no faces")
            return {'CANCELLED'}
        tri = meshdata.triangulate(arrays)
        si = meshdata.SolverInput(arrays, tri)
        # The search runs here, not on a worker: about a second at 50k vertices (10 s for a
        # pants search that gets stuck), so the cursor says Blender is busy meanwhile.
        window = context.window
        if window is not None:
            window.cursor_set('WAIT')
        try:
            # A pants search that gets stuck still selects what it found, to be completed by hand.
            found, shortfall = hqd.automatic_loops_or_fewer(si.vertices, si.triangles, mode=self.auto_mode)
            loops = meshdata.move_loops_off_diagonals(arrays, tri, si.loops_to_mesh(found))
            mask = meshdata.loop_edge_mask(arrays, loops)
        except hqd.Error as ex:
            self.report({'ERROR'}, si.mesh_vertex_ids(str(ex)))
            return {'CANCELLED'}
        except meshdata.LoopError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        finally:
            if window is not None:
                window.cursor_set('DEFAULT')
        if self.action == 'SELECT':
            _edge_select_mode(context)
        with _ObjectMode(context, obj):
            revealed = meshdata.select_edges(obj.data, mask, seams=self.action == 'SEAM')
        settings.loop_source = 'SEAMS' if self.action == 'SEAM' else 'SELECTED'
        props.set_loop_list(obj, loops)
        self.report({'INFO'}, "HQD: %d automatic loops (%s), %d edges"
                    % (len(loops), self.auto_mode, int(mask.sum())))
        if revealed:
            self.report({'WARNING'}, "HQD: %d loop edges were hidden and are now shown" % revealed)
        if shortfall:
            self.report({'WARNING'}, "HQD: " + shortfall)
        return {'FINISHED'}


class HQD_OT_select_loop(bpy.types.Operator):
    """Select the edges of one loop of the list"""
    bl_idname = "hqd.select_loop"
    bl_label = "Select Loop"
    bl_options = {'REGISTER', 'UNDO'}

    index: IntProperty(name="Index", default=-1, description="Loop of the list (-1: the active one)")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return _poll_mesh(cls, context) and len(obj.hqd_loops) > 0

    def execute(self, context):
        obj = context.active_object
        i = self.index if self.index >= 0 else obj.hqd_loops_index
        if not 0 <= i < len(obj.hqd_loops):
            self.report({'ERROR'}, "no loop %d in the list" % i)
            return {'CANCELLED'}
        arrays = _read(obj)
        try:
            cycle = [int(v) for v in obj.hqd_loops[i].key.split(",")]
            if max(cycle) >= arrays.num_vertices:
                raise meshdata.LoopError("loop %d no longer fits the mesh; refresh the list" % i)
            mask = meshdata.loop_edge_mask(arrays, [cycle])
        except (ValueError, meshdata.LoopError) as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        _edge_select_mode(context)
        with _ObjectMode(context, obj):
            revealed = meshdata.select_edges(obj.data, mask)
        if revealed:
            self.report({'WARNING'}, "HQD: %d loop edges were hidden and are now shown" % revealed)
        return {'FINISHED'}


class HQD_OT_preview(bpy.types.Operator):
    """Show the HQD UV map with a checker material (or restore the materials it replaced)"""
    bl_idname = "hqd.preview"
    bl_label = "Checker Preview"
    bl_options = {'REGISTER', 'UNDO'}

    uv_name: StringProperty(name="UV Map", default="")
    scale: FloatProperty(name="Scale", default=0.0, min=0.0, description="Checker squares per "
                         "unit (0: the panel's setting)")
    action: EnumProperty(name="Action", default='SHOW', items=[
        ('SHOW', "Show", "Assign the checker material"),
        ('HIDE', "Remove", "Restore the materials the preview replaced"),
    ])
    shading: BoolProperty(name="Material Preview", default=True,
                          description="Switch a Solid viewport to Material Preview shading")

    @classmethod
    def poll(cls, context):
        return _poll_mesh(cls, context)

    def execute(self, context):
        obj = context.active_object
        settings = context.scene.hqd_settings
        if self.action == 'HIDE':
            if not preview.remove(obj):
                self.report({'INFO'}, "HQD: no checker preview on %s" % obj.name)
            return {'FINISHED'}
        uv_name = self.uv_name or settings.uv_name
        if obj.mode == 'EDIT':
            obj.update_from_editmode()
        if uv_name not in obj.data.uv_layers:
            self.report({'ERROR'}, "the mesh has no UV map \"%s\"; parameterize first" % uv_name)
            return {'CANCELLED'}
        preview.assign(obj, uv_name, self.scale or settings.checker_scale)
        space = context.space_data
        if self.shading and space is not None and space.type == 'VIEW_3D' and \
                space.shading.type == 'SOLID':
            space.shading.type = 'MATERIAL'
        return {'FINISHED'}


CLASSES = (HQD_OT_parameterize, HQD_OT_refresh_loops, HQD_OT_select_automatic_loops,
           HQD_OT_select_loop, HQD_OT_preview)


@bpy.app.handlers.persistent
def _forget_runs(*_args):
    # After undo, redo or loading a file the panel's last-run summary may describe data that is
    # no longer there.
    LAST_RUN.clear()


_HANDLERS = (bpy.app.handlers.undo_post, bpy.app.handlers.redo_post, bpy.app.handlers.load_post)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    for h in _HANDLERS:
        if _forget_runs not in h:
            h.append(_forget_runs)


def unregister():
    for h in _HANDLERS:
        while _forget_runs in h:
            h.remove(_forget_runs)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
