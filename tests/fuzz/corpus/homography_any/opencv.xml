<?xml version="1.0"?>
<opencv_storage>
<H type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    1.1 0.02 -15.5 -0.01 0.98 20.25 1.0e-05 2.0e-06 1.</data></H>
</opencv_storage>
