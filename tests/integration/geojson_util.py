"""GeoJSON feature collections in EPSG:32633 for the integration scripts' hand-made
networks: ids 1, 2, ... and names f1, f2, ... in list order."""
CRS = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32633"}}


def geoms_fc(geoms):
    return {"type": "FeatureCollection", "crs": CRS, "features": [
        {"type": "Feature", "id": i + 1, "properties": {"name": "f%d" % (i + 1)}, "geometry": g}
        for i, g in enumerate(geoms)]}


def lines_fc(lines):
    return geoms_fc([{"type": "LineString", "coordinates": c} for c in lines])
