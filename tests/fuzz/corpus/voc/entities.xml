<!DOCTYPE annotation>
<annotation><object><name>a&amp;b&#x41;&#66;</name><bndbox><xmin>0</xmin><ymin>0</ymin><xmax>1e3</xmax><ymax>1</ymax></bndbox></object></annotation>