//! CP/M program runner (being written).
