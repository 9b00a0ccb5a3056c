"""LeafSystems and Diagrams of drake-wmr (imported as ``drake_wmr.systems``)."""
