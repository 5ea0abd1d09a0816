<?xml version="1.0" encoding="utf-8"?>
<!-- written by a labelling tool -->
<annotation verified="yes">
  <filename>img1.jpg</filename>
  <size><width>3840</width><height>2160</height><depth>3</depth></size>
  <object>
    <name>car</name><difficult>0</difficult>
    <bndbox><xmin>10</xmin><ymin>20</ymin><xmax>50</xmax><ymax>40.5</ymax></bndbox>
  </object>
  <object>
    <name><![CDATA[truck]]></name><difficult>1</difficult>
    <bndbox attr='a &gt; b'><xmin>100</xmin><ymin>100</ymin><xmax>200</xmax><ymax>150</ymax></bndbox>
    <score>0.8</score>
  </object>
  <object><name>3</name><bndbox><xmin>0</xmin><ymin>0</ymin><xmax>4</xmax><ymax>4</ymax></bndbox><confidence>0.25</confidence></object>
</annotation>
