<scene version="3.0.0"><include filename="cornell-box.xml"/></scene>
