//! The best rigid alignment (rotation and translation) of points onto a target surface.
