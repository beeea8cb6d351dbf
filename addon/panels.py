# The sidebar panel (View3D > N > HQD), the loop list and the UV menu (U) entry.

import textwrap

import bpy

from . import native, operators, preview


def _chars(context):
    """About how many characters of label text fit the region's width."""
    region = getattr(context, "region", None)
    scale = context.preferences.system.ui_scale if context is not None else 1.0
    return max(16, int((region.width if region else 300) / (8.0 * scale)) - 5)


def _wrapped(layout, text, icon='NONE', width=38):
    col = layout.column(align=True)
    for i, line in enumerate(textwrap.wrap(text, width) or [""]):
        col.label(text=line, icon=icon if i == 0 else 'BLANK1')


def draw_module_status(layout, context=None):
    """Says why the native module is missing; returns True when it is available."""
    if native.available():
        return True
    box = layout.box()
    box.label(text="Native module not available", icon='ERROR')
    _wrapped(box, native.error, width=_chars(context) if context else 60)
    return False


class HQD_UL_loops(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index=0,
                  flt_flag=0):
        split = layout.split(factor=0.55, align=True)
        # Numbered from 0 like the library's messages ("loop 0 is contractible ...").
        split.label(text="%d: %d edges" % (index, item.length))
        split.prop(item, "weight", text="")


class HQD_PT_main(bpy.types.Panel):
    bl_label = "Quadratic Differential UVs"
    bl_idname = "HQD_PT_main"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "HQD"

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH'

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        settings = context.scene.hqd_settings
        ok = draw_module_status(layout, context)
        width = _chars(context)

        layout.prop(settings, "loop_source")
        row = layout.row()
        row.template_list("HQD_UL_loops", "", obj, "hqd_loops", obj, "hqd_loops_index", rows=3)
        col = row.column(align=True)
        col.operator("hqd.refresh_loops", text="", icon='FILE_REFRESH')
        col.operator("hqd.select_loop", text="", icon='RESTRICT_SELECT_OFF')
        if len(obj.hqd_loops) == 0:
            layout.label(text="No loops: automatic", icon='INFO')
        row = layout.row(align=True)
        row.prop(settings, "auto_mode", text="")
        sub = row.row(align=True)
        sub.enabled = ok
        op = sub.operator("hqd.select_automatic_loops", text="Select", icon='RESTRICT_SELECT_OFF')
        op.auto_mode, op.action = settings.auto_mode, 'SELECT'
        op = sub.operator("hqd.select_automatic_loops", text="", icon='MOD_EDGESPLIT')
        op.auto_mode, op.action = settings.auto_mode, 'SEAM'

        col = layout.column(align=True)
        col.prop(settings, "uv_name", text="", icon='GROUP_UVS')
        row = col.row(align=True)
        row.prop(settings, "overwrite", toggle=True)
        row.prop(settings, "mark_seams", toggle=True)

        row = layout.row()
        row.scale_y = 1.4
        row.enabled = ok
        row.operator("hqd.parameterize", text="Parameterize", icon='UV')

        row = layout.row(align=True)
        row.prop(settings, "checker_scale", text="Checker")
        row.operator("hqd.preview", text="", icon='TEXTURE').action = 'SHOW'
        if preview.is_active(obj):
            row.operator("hqd.preview", text="", icon='X').action = 'HIDE'

        last = operators.LAST_RUN.get(obj.name)
        if last:
            box = layout.box()
            text = last["message"]
            text = text[len("HQD: "):] if text.startswith("HQD: ") else text
            _wrapped(box, text, icon='CHECKMARK' if last["ok"] else 'ERROR', width=width)


class HQD_PT_solver(bpy.types.Panel):
    bl_label = "Solver"
    bl_idname = "HQD_PT_solver"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "HQD"
    bl_parent_id = "HQD_PT_main"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        settings = context.scene.hqd_settings
        col = self.layout.column()
        col.prop(settings, "diffusion")
        col.prop(settings, "tolerance_log10")
        col.label(text="Tolerance %.3g" % settings.tolerance)
        col.prop(settings, "max_moves")
        if native.available():
            col.label(text="hqd %s (%s)" % (native.version(), native.backend()), icon='INFO')


def menu_func(self, context):
    self.layout.separator()
    self.layout.operator("hqd.parameterize", text="Parameterize (Quadratic Differential)")


CLASSES = (HQD_UL_loops, HQD_PT_main, HQD_PT_solver)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_uv_map.append(menu_func)


def unregister():
    bpy.types.VIEW3D_MT_uv_map.remove(menu_func)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
