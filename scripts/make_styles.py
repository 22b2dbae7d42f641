"""Regenerate resources/styles/gcp_residuals.qml, footprint.qml and discharge_profile.qml with the QGIS API.

    QT_QPA_PLATFORM=offscreen /usr/bin/python3 scripts/make_styles.py resources/styles
"""
import sys
from qgis.core import *
from qgis.PyQt.QtGui import QColor
app = QgsApplication([], False); app.initQgis()
out = sys.argv[1]
# GCP residuals: graduated circles by residual_px
lyr = QgsVectorLayer("Point?crs=EPSG:3346&field=id:string&field=residual_px:double&field=residual_m:double", "gcps", "memory")
ranges = []
for lo, hi, col, label in [(0, 0.5, "#1a9641", "< 0.5 px"), (0.5, 1.0, "#a6d96a", "0.5 - 1 px"),
                           (1.0, 2.0, "#fdae61", "1 - 2 px"), (2.0, 1e9, "#d7191c", "> 2 px")]:
    sym = QgsMarkerSymbol.createSimple({"name": "cross2", "color": col, "outline_color": col, "size": "4", "outline_width": "0.8"})
    ring = QgsSimpleMarkerSymbolLayer.create({"name": "circle", "color": "0,0,0,0", "outline_color": col, "size": "6", "outline_width": "0.6"})
    sym.appendSymbolLayer(ring)
    ranges.append(QgsRendererRange(lo, hi, sym, label))
r = QgsGraduatedSymbolRenderer("residual_px", ranges)
lyr.setRenderer(r)
pal = QgsPalLayerSettings(); pal.fieldName = "concat(\"id\", ': ', format_number(\"residual_px\", 2), ' px')"; pal.isExpression = True
fmt = QgsTextFormat(); fmt.setSize(8); buf = QgsTextBufferSettings(); buf.setEnabled(True); buf.setSize(0.8); fmt.setBuffer(buf); pal.setFormat(fmt)
lyr.setLabeling(QgsVectorLayerSimpleLabeling(pal)); lyr.setLabelsEnabled(True)
print(lyr.saveNamedStyle(out + "/gcp_residuals.qml"))
# Footprint: outline only
lyr2 = QgsVectorLayer("Polygon?crs=EPSG:3346", "footprint", "memory")
sym = QgsFillSymbol.createSimple({"color": "0,0,0,0", "outline_color": "#ff7f00", "outline_width": "0.6", "outline_style": "dash"})
lyr2.setRenderer(QgsSingleSymbolRenderer(sym))
print(lyr2.saveNamedStyle(out + "/footprint.qml"))
# Discharge profile stations: measured vs filled, size by unit discharge
lyr3 = QgsVectorLayer("Point?crs=EPSG:3346&field=section_id:string&field=unit_q:double&field=filled:integer", "profile", "memory")
cats = []
for value, col, label, shape in [(0, "#2166ac", "measured velocity", "circle"), (1, "#f4a582", "filled (gap filling)", "diamond")]:
    sym = QgsMarkerSymbol.createSimple({"name": shape, "color": col, "outline_color": "#333333", "size": "2.2"})
    sym.setDataDefinedSize(QgsProperty.fromExpression('scale_linear(abs("unit_q"), 0, maximum(abs("unit_q")), 1.2, 4.5)'))
    cats.append(QgsRendererCategory(value, sym, label))
lyr3.setRenderer(QgsCategorizedSymbolRenderer("filled", cats))
print(lyr3.saveNamedStyle(out + "/discharge_profile.qml"))
app.exitQgis()
