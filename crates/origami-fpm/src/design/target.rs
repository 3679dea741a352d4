//! Target surfaces of an inverse design and the signed distance of a point to them.
