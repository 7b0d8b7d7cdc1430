SCHEMA = {}
def build(cfg):
    raise NotImplementedError
