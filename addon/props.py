# Properties: the panel's settings (per scene) and the loop list with weights (per object).

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       IntProperty, PointerProperty, StringProperty)

LOOP_SOURCE_ITEMS = [
    ('SELECTED', "Selected Edges", "Loops from the selected edges (nothing selected: automatic loops)"),
    ('SEAMS', "Marked Seams", "Loops from the edges marked as seams (none marked: automatic loops)"),
]
AUTO_MODE_ITEMS = [
    ('handles', "Handles", "One loop around each handle (g loops)"),
    ('tunnels', "Tunnels", "One loop through each tunnel (g loops)"),
    ('pants', "Pants", "A pants decomposition: the g handle loops and 2g - 3 more (3g - 3 in all)"),
]
DIFFUSION_ITEMS = [
    ('three-step', "Three-Step", "The paper's three-step diffusion (Algorithm 2)"),
    ('gtp', "GTP", "The baseline greedy diffusion"),
]


class HQD_LoopItem(bpy.types.PropertyGroup):
    """One closed edge loop of the selection and its weight."""
    weight: FloatProperty(name="Weight", description="Weight of this loop (the width of its "
                          "strip in the parameterization); at least 1e-6 of the largest weight",
                          default=1.0, min=1e-5, soft_max=10.0)
    length: IntProperty(name="Edges", description="Number of edges of the loop", default=0)
    key: StringProperty(name="Vertices", description="The loop's vertex cycle, in canonical form")


class HQD_Settings(bpy.types.PropertyGroup):
    loop_source: EnumProperty(name="Loops", items=LOOP_SOURCE_ITEMS, default='SELECTED',
                              description="Where the loops come from")
    auto_mode: EnumProperty(name="Automatic", items=AUTO_MODE_ITEMS, default='handles',
                            description="Which loops to find when none are given")
    uv_name: StringProperty(name="UV Map", default="HQD", maxlen=63,
                            description="Name of the UV map to write")
    overwrite: BoolProperty(name="Overwrite", default=False,
                            description="Replace an existing UV map of that name")
    mark_seams: BoolProperty(name="Mark Seams", default=False,
                             description="Replace the mesh's seams by the cut of the layout")
    diffusion: EnumProperty(name="Diffusion", items=DIFFUSION_ITEMS, default='three-step')
    # Blender shows at most 6 decimals, so the panel edits the tolerance's exponent.
    tolerance_log10: FloatProperty(name="Tolerance (log10)", default=-7.0, min=-12.0, max=-2.0,
                                   step=50, precision=1,
                                   description="Relative step tolerance of the diffusion, as a "
                                   "power of ten (-7: 1e-7)")
    max_moves: IntProperty(name="Max Moves", default=0, min=0,
                           description="Cap on Whitehead moves in all; a run that reaches it stops "
                           "unconverged (0: the library's default, 20000 per vertex)")
    checker_scale: FloatProperty(name="Checker Scale", default=16.0, min=1.0, soft_max=100.0,
                                 description="Squares per unit of the preview checker")


    @property
    def tolerance(self):
        return 10.0 ** self.tolerance_log10


CLASSES = (HQD_LoopItem, HQD_Settings)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.hqd_settings = PointerProperty(type=HQD_Settings)
    bpy.types.Object.hqd_loops = CollectionProperty(type=HQD_LoopItem)
    bpy.types.Object.hqd_loops_index = IntProperty(default=0)


def unregister():
    del bpy.types.Object.hqd_loops_index
    del bpy.types.Object.hqd_loops
    del bpy.types.Scene.hqd_settings
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)


def weights_for(obj, loops):
    """The weight of each loop from the object's list (1.0 for a loop not in it)."""
    from .meshdata import loop_key
    known = {item.key: item.weight for item in obj.hqd_loops}
    return [float(known.get(loop_key(c), 1.0)) for c in loops]


def set_loop_list(obj, loops, weights=None):
    """Replaces the object's list by `loops`, keeping the weight of a loop already listed."""
    from .meshdata import loop_key
    known = {item.key: item.weight for item in obj.hqd_loops}
    obj.hqd_loops.clear()
    for n, cycle in enumerate(loops):
        item = obj.hqd_loops.add()
        item.key = loop_key(cycle)
        item.length = len(cycle)
        item.weight = weights[n] if weights is not None else known.get(item.key, 1.0)
    obj.hqd_loops_index = min(obj.hqd_loops_index, max(len(loops) - 1, 0))
