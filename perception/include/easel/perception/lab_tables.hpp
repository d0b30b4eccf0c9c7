#pragma once
// OpenCV's CIELAB conversion tables. OpenCV builds them on the first BGR↔Lab conversion of the
// process, 8-bit or float, whatever the image size: ~100 ms of software floating point, and not
// thread-safe (an unguarded static flag). A fresh `easel run` spent them inside its background
// stage. Every Lab conversion in Easel therefore first calls await_lab_tables(); a program that
// will convert colours calls start_building_lab_tables() when it starts, so the tables are built
// on a thread of their own while the first stages of a job run.

namespace easel::perception {

/// Starts building the tables on a thread of its own, once per process; returns at once.
void start_building_lab_tables();

/// Returns once the tables are built (building them on this thread when nobody has started).
void await_lab_tables();

}  // namespace easel::perception
