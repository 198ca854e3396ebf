/*
 * version.h - the version of w3d, one for every program (w3d-server,
 * w3d-render, w3d-bench, w3d-loadgen print it for --version).
 */
#ifndef W3D_VERSION_H
#define W3D_VERSION_H

#define W3D_VERSION "0.1.0"

#endif
