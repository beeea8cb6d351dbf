# HQD UV: global conformal UVs for closed high-genus meshes from holomorphic quadratic
# differentials (Zhao, Wang & Wang).  Registration only; see operators.py (what the buttons do),
# panels.py (the sidebar), props.py (settings, loop list), meshdata.py (Blender <-> arrays),
# preview.py (checker material), native.py (loading the C++ module), headless.py (command line).
#
# Installs as a legacy add-on (bl_info, Blender 3.x / 4.x) and as an extension (Blender 4.2+,
# blender_manifest.toml); every import is relative so both package names work.

bl_info = {
    "name": "HQD UV (Quadratic Differential Parameterization)",
    "author": "hqd-uv contributors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > HQD; UV menu (U) in Edit Mode",
    "description": "Global conformal UVs for closed meshes of genus >= 1 with 4g-4 cone points",
    "category": "UV",
}

if "bpy" in locals():
    import importlib
    for _m in (native, meshdata, props, preview, operators, panels):  # noqa: F821 (reload)
        importlib.reload(_m)
else:
    from . import native, meshdata, props, preview, operators, panels

import bpy


class HQD_AddonPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    def draw(self, context):
        layout = self.layout
        if panels.draw_module_status(layout):
            layout.label(text="hqd %s (%s) loaded from %s" % (native.version(), native.backend(), native.origin),
                         icon='CHECKMARK')


def register():
    native.load(retry=True)
    bpy.utils.register_class(HQD_AddonPreferences)
    props.register()
    operators.register()
    panels.register()


def unregister():
    panels.unregister()
    operators.unregister()
    props.unregister()
    bpy.utils.unregister_class(HQD_AddonPreferences)
