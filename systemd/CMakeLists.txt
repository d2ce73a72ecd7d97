# Owned by its module; see the README for the layout.
