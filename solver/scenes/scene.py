"""The Scene: what a run needs, assembled by a scene module's build(cfg)."""


class Scene:
    """What a run needs: the model, its recorders and their extra coordinates, stop rules, derived attributes."""

    def __init__(self, model, title, recorders=(), coords=None, stop_rules=(), u_scale=None, period=None,
                 finish=None, static=None):
        self.model, self.title = model, title
        self.recorders, self.coords = list(recorders), dict(coords or {})
        self.stop_rules, self.u_scale, self.period = list(stop_rules), u_scale, period
        self.finish = finish or (lambda sim: {})
        self.static = static or {}
