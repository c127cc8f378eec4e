<?xml version='1.0' encoding='utf-8'?>
<XcosTemplates>
  <Template gui="GENSIN_f">
    <BasicBlock id="-33a5cc79:1a282a7e59d:-7ffe" parent="0:2:0" interfaceFunctionName="GENSIN_f" blockType="c" dependsOnU="0" dependsOnT="1" simulationFunctionName="gensin" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="1" />
        <data line="1" column="0" value="1" />
        <data line="2" column="0" value="0" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="3">
        <data line="0" column="0" realPart="1.0" />
        <data line="0" column="1" realPart="1.0" />
        <data line="0" column="2" realPart="0.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="60.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitOutputPort id="-33a5cc79:1a282a7e59d:-7ffd" parent="-33a5cc79:1a282a7e59d:-7ffe" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SampleCLK">
    <BasicBlock id="-33a5cc79:1a282a7e59d:-7ffc" parent="0:2:0" interfaceFunctionName="SampleCLK" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="sampleclk" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="2" width="1">
        <data line="0" column="0" value="0.1" />
        <data line="1" column="0" value="0.05" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="2">
        <data line="0" column="0" realPart="0.1" />
        <data line="0" column="1" realPart="0.05" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <CommandPort id="-33a5cc79:1a282a7e59d:-7ffb" parent="-33a5cc79:1a282a7e59d:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="-1.0" style="" value="" />
  </Template>
  <Template gui="SAMPHOLD_m">
    <BasicBlock id="-33a5cc79:1a282a7e59d:-7ffa" parent="0:2:0" interfaceFunctionName="SAMPHOLD_m" blockType="d" dependsOnU="1" dependsOnT="0" simulationFunctionName="samphold4_m" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-33a5cc79:1a282a7e59d:-7ff9" parent="-33a5cc79:1a282a7e59d:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-33a5cc79:1a282a7e59d:-7ff8" parent="-33a5cc79:1a282a7e59d:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ControlPort id="-33a5cc79:1a282a7e59d:-7ff7" parent="-33a5cc79:1a282a7e59d:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="TOWS_c">
    <BasicBlock id="-33a5cc79:1a282a7e59d:-7ff6" parent="0:2:0" interfaceFunctionName="TOWS_c" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="tows_c" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="1000" />
        <data line="1" column="0" value="Y" />
        <data line="2" column="0" value="0" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="3" intPrecision="sci_int32">
        <data line="0" column="0" value="1000" />
        <data line="0" column="1" value="1" />
        <data line="0" column="2" value="89" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="360.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-33a5cc79:1a282a7e59d:-7ff5" parent="-33a5cc79:1a282a7e59d:-7ff6" ordering="1" initialState="0.0" style="" value="" />
    <ControlPort id="-33a5cc79:1a282a7e59d:-7ff4" parent="-33a5cc79:1a282a7e59d:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CLOCK_c">
    <BasicBlock id="-33a5cc79:1a282a7e59d:-7ff3" parent="0:2:0" interfaceFunctionName="CLOCK_c" blockType="h" dependsOnU="0" dependsOnT="0" simulationFunctionName="csuper" simulationFunctionType="DEFAULT" style="">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="420.0" y="0.0" width="40.0" height="40.0" />
      <SuperBlockDiagram as="child" background="-1" gridEnabled="1" title="">
        <Array as="context" scilabClass="String[]" />
        <mxGraphModel as="model">
          <root>
            <mxCell id="-33a5cc79:1a282a7e59e:-7ff3" />
            <mxCell id="-33a5cc79:1a282a7e59f:-7ff3" parent="-33a5cc79:1a282a7e59e:-7ff3" />
            <EventOutBlock id="-33a5cc79:1a282a7e59d:-7ff2" parent="-33a5cc79:1a282a7e59f:-7ff3" interfaceFunctionName="CLKOUT_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="output" simulationFunctionType="DEFAULT" style="">
              <ScilabString as="exprs" height="1" width="1">
                <data line="0" column="0" value="1" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="1" />
              </ScilabInteger>
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="399.0" y="162.0" width="20.0" height="20.0" />
            </EventOutBlock>
            <ControlPort id="-33a5cc79:1a282a7e59d:-7ff1" parent="-33a5cc79:1a282a7e59d:-7ff2" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
            <BasicBlock id="-33a5cc79:1a282a7e59d:-7ff0" parent="-33a5cc79:1a282a7e59f:-7ff3" interfaceFunctionName="EVTDLY_c" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="evtdly4" simulationFunctionType="C_OR_FORTRAN" style="">
              <ScilabString as="exprs" height="2" width="1">
                <data line="0" column="0" value="0.01" />
                <data line="1" column="0" value="0" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="1" width="2">
                <data line="0" column="0" realPart="0.01" />
                <data line="0" column="1" realPart="0.0" />
              </ScilabDouble>
              <ScilabDouble as="integerParameters" height="0" width="0" />
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="320.0" y="232.0" width="40.0" height="40.0" />
            </BasicBlock>
            <ControlPort id="-33a5cc79:1a282a7e59d:-7fef" parent="-33a5cc79:1a282a7e59d:-7ff0" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
            <CommandPort id="-33a5cc79:1a282a7e59d:-7fee" parent="-33a5cc79:1a282a7e59d:-7ff0" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
            <SplitBlock id="-33a5cc79:1a282a7e59d:-7fed" parent="-33a5cc79:1a282a7e59f:-7ff3" interfaceFunctionName="CLKSPLIT_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="split" simulationFunctionType="DEFAULT" style="">
              <ScilabDouble as="exprs" height="0" width="0" />
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabDouble as="integerParameters" height="0" width="0" />
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="380.71066" y="172.0" width="0.3333333333333333" height="0.3333333333333333" />
            </SplitBlock>
            <ControlPort id="-33a5cc79:1a282a7e59d:-7fec" parent="-33a5cc79:1a282a7e59d:-7fed" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
            <CommandPort id="-33a5cc79:1a282a7e59d:-7feb" parent="-33a5cc79:1a282a7e59d:-7fed" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="-1.0" style="" value="" />
            <CommandPort id="-33a5cc79:1a282a7e59d:-7fea" parent="-33a5cc79:1a282a7e59d:-7fed" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="-1.0" style="" value="" />
            <CommandControlLink id="-33a5cc79:1a282a7e59d:-7fe9" parent="-33a5cc79:1a282a7e59f:-7ff3" source="-33a5cc79:1a282a7e59d:-7fee" target="-33a5cc79:1a282a7e59d:-7fec" style="" value="">
              <mxGeometry as="geometry">
                <mxPoint as="sourcePoint" x="340.0" y="226.29" />
                <Array as="points">
                  <mxPoint x="340.0" y="172.0" />
                </Array>
                <mxPoint as="targetPoint" x="380.71" y="172.0" />
              </mxGeometry>
            </CommandControlLink>
            <CommandControlLink id="-33a5cc79:1a282a7e59d:-7fe8" parent="-33a5cc79:1a282a7e59f:-7ff3" source="-33a5cc79:1a282a7e59d:-7feb" target="-33a5cc79:1a282a7e59d:-7ff1" style="" value="">
              <mxGeometry as="geometry">
                <mxPoint as="sourcePoint" x="380.71" y="172.0" />
                <Array as="points" />
                <mxPoint as="targetPoint" x="399.0" y="172.0" />
              </mxGeometry>
            </CommandControlLink>
            <CommandControlLink id="-33a5cc79:1a282a7e59d:-7fe7" parent="-33a5cc79:1a282a7e59f:-7ff3" source="-33a5cc79:1a282a7e59d:-7fea" target="-33a5cc79:1a282a7e59d:-7fef" style="" value="">
              <mxGeometry as="geometry">
                <mxPoint as="sourcePoint" x="380.71" y="172.0" />
                <Array as="points">
                  <mxPoint x="380.71" y="302.0" />
                  <mxPoint x="340.0" y="302.0" />
                </Array>
                <mxPoint as="targetPoint" x="340.0" y="277.71" />
              </mxGeometry>
            </CommandControlLink>
          </root>
        </mxGraphModel>
        <mxCell as="defaultParent" id="-33a5cc79:1a282a7e59f:-7ff3" parent="-33a5cc79:1a282a7e59e:-7ff3" />
      </SuperBlockDiagram>
    </BasicBlock>
    <CommandPort id="-33a5cc79:1a282a7e59d:-7fe6" parent="-33a5cc79:1a282a7e59d:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="-1.0" style="" value="" />
  </Template>
  <Template gui="CLR">
    <BasicBlock id="5d71d50a:1a282a317d1:-7ffc" parent="0:2:0" interfaceFunctionName="CLR" blockType="c" dependsOnU="0" dependsOnT="1" simulationFunctionName="csslti4" simulationFunctionType="C_OR_FORTRAN" style="CLR;displayedLabel=$\small\mathsf\frac{2\,s+1}{s^{2}+3\,s+2}$">
      <ScilabString as="exprs" height="2" width="1">
        <data line="0" column="0" value="2*s+1" />
        <data line="1" column="0" value="s^2+3*s+2" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="9">
        <data line="0" column="0" realPart="0.0" />
        <data line="0" column="1" realPart="-2.0" />
        <data line="0" column="2" realPart="1.0" />
        <data line="0" column="3" realPart="-3.0" />
        <data line="0" column="4" realPart="0.0" />
        <data line="0" column="5" realPart="1.0" />
        <data line="0" column="6" realPart="1.0" />
        <data line="0" column="7" realPart="2.0" />
        <data line="0" column="8" realPart="0.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="1" width="2">
        <data line="0" column="0" realPart="0.0" />
        <data line="0" column="1" realPart="0.0" />
      </ScilabDouble>
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="5d71d50a:1a282a317d1:-7ffb" parent="5d71d50a:1a282a317d1:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="5d71d50a:1a282a317d1:-7ffa" parent="5d71d50a:1a282a317d1:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CLSS">
    <BasicBlock id="5d71d50a:1a282a317d1:-7ff9" parent="0:2:0" interfaceFunctionName="CLSS" blockType="c" dependsOnU="0" dependsOnT="1" simulationFunctionName="csslti4" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="5" width="1">
        <data line="0" column="0" value="[0 1;-2 -3]" />
        <data line="1" column="0" value="[0;1]" />
        <data line="2" column="0" value="[1 0]" />
        <data line="3" column="0" value="0" />
        <data line="4" column="0" value="[0.5;0]" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="9">
        <data line="0" column="0" realPart="0.0" />
        <data line="0" column="1" realPart="-2.0" />
        <data line="0" column="2" realPart="1.0" />
        <data line="0" column="3" realPart="-3.0" />
        <data line="0" column="4" realPart="0.0" />
        <data line="0" column="5" realPart="1.0" />
        <data line="0" column="6" realPart="1.0" />
        <data line="0" column="7" realPart="0.0" />
        <data line="0" column="8" realPart="0.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="1" width="2">
        <data line="0" column="0" realPart="0.5" />
        <data line="0" column="1" realPart="0.0" />
      </ScilabDouble>
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="5d71d50a:1a282a317d1:-7ff8" parent="5d71d50a:1a282a317d1:-7ff9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="5d71d50a:1a282a317d1:-7ff7" parent="5d71d50a:1a282a317d1:-7ff9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="INTEGRAL_f">
    <BasicBlock id="5d71d50a:1a282a317d1:-7ff6" parent="0:2:0" interfaceFunctionName="INTEGRAL_f" blockType="c" dependsOnU="0" dependsOnT="1" simulationFunctionName="integr" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="1" width="1">
        <data line="0" column="0" realPart="1.0" />
      </ScilabDouble>
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="5d71d50a:1a282a317d1:-7ff5" parent="5d71d50a:1a282a317d1:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="5d71d50a:1a282a317d1:-7ff4" parent="5d71d50a:1a282a317d1:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="INTEGRAL_m">
    <BasicBlock id="5d71d50a:1a282a317d1:-7ff3" parent="0:2:0" interfaceFunctionName="INTEGRAL_m" blockType="c" dependsOnU="0" dependsOnT="1" simulationFunctionName="integral_func" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="5" width="1">
        <data line="0" column="0" value="0" />
        <data line="1" column="0" value="0" />
        <data line="2" column="0" value="1" />
        <data line="3" column="0" value="0.5" />
        <data line="4" column="0" value="-1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="2">
        <data line="0" column="0" realPart="0.5" />
        <data line="0" column="1" realPart="-1.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabDouble as="state" height="1" width="1">
        <data line="0" column="0" realPart="0.0" />
      </ScilabDouble>
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="300.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="5d71d50a:1a282a317d1:-7ff2" parent="5d71d50a:1a282a317d1:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="5d71d50a:1a282a317d1:-7ff1" parent="5d71d50a:1a282a317d1:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CONST_m">
    <BasicBlock id="5d71d50a:1a282a317d1:-7ff0" parent="0:2:0" interfaceFunctionName="CONST_m" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="cstblk4_m" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList">
        <ScilabDouble height="1" width="1">
          <data line="0" column="0" realPart="1.0" />
        </ScilabDouble>
      </Array>
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="360.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitOutputPort id="5d71d50a:1a282a317d1:-7fef" parent="5d71d50a:1a282a317d1:-7ff0" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="MUX">
    <BasicBlock id="5d71d50a:1a282a317d1:-7fee" parent="0:2:0" interfaceFunctionName="MUX" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="multiplex" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="4" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="4" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="420.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="5d71d50a:1a282a317d1:-7fed" parent="5d71d50a:1a282a317d1:-7fee" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="5d71d50a:1a282a317d1:-7fec" parent="5d71d50a:1a282a317d1:-7fee" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-2" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="5d71d50a:1a282a317d1:-7feb" parent="5d71d50a:1a282a317d1:-7fee" ordering="3" dataType="REAL_MATRIX" dataColumns="1" dataLines="-3" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="5d71d50a:1a282a317d1:-7fea" parent="5d71d50a:1a282a317d1:-7fee" ordering="4" dataType="REAL_MATRIX" dataColumns="1" dataLines="-4" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="5d71d50a:1a282a317d1:-7fe9" parent="5d71d50a:1a282a317d1:-7fee" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="0" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SPLIT_f">
    <SplitBlock id="5d71d50a:1a282a317d1:-7fe8" parent="0:2:0" interfaceFunctionName="SPLIT_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="lsplit" simulationFunctionType="DEFAULT" style="">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="480.0" y="0.0" width="40.0" height="40.0" />
    </SplitBlock>
    <ExplicitInputPort id="5d71d50a:1a282a317d1:-7fe7" parent="5d71d50a:1a282a317d1:-7fe8" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="5d71d50a:1a282a317d1:-7fe6" parent="5d71d50a:1a282a317d1:-7fe8" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="5d71d50a:1a282a317d1:-7fe5" parent="5d71d50a:1a282a317d1:-7fe8" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="5d71d50a:1a282a317d1:-7fe4" parent="5d71d50a:1a282a317d1:-7fe8" ordering="3" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="TIME_DELAY">
    <BasicBlock id="-25b80cef:1a282a231a9:-7ffc" parent="0:2:0" interfaceFunctionName="TIME_DELAY" blockType="x" dependsOnU="0" dependsOnT="1" simulationFunctionName="time_delay" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="0.1" />
        <data line="1" column="0" value="0" />
        <data line="2" column="0" value="1024" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="2">
        <data line="0" column="0" realPart="0.1" />
        <data line="0" column="1" realPart="0.0" />
      </ScilabDouble>
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1024" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-25b80cef:1a282a231a9:-7ffb" parent="-25b80cef:1a282a231a9:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-25b80cef:1a282a231a9:-7ffa" parent="-25b80cef:1a282a231a9:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="VARIABLE_DELAY">
    <BasicBlock id="-25b80cef:1a282a231a9:-7ff9" parent="0:2:0" interfaceFunctionName="VARIABLE_DELAY" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="variable_delay" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="0.5" />
        <data line="1" column="0" value="0" />
        <data line="2" column="0" value="1024" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="2">
        <data line="0" column="0" realPart="0.5" />
        <data line="0" column="1" realPart="0.0" />
      </ScilabDouble>
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1024" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-25b80cef:1a282a231a9:-7ff8" parent="-25b80cef:1a282a231a9:-7ff9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="-25b80cef:1a282a231a9:-7ff7" parent="-25b80cef:1a282a231a9:-7ff9" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-25b80cef:1a282a231a9:-7ff6" parent="-25b80cef:1a282a231a9:-7ff9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="DEMUX">
    <BasicBlock id="31abb149:1a282a23f57:-7ff4" parent="0:2:0" interfaceFunctionName="DEMUX" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="multiplex" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="2" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="2" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="300.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="31abb149:1a282a23f57:-7ff3" parent="31abb149:1a282a23f57:-7ff4" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="0" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="31abb149:1a282a23f57:-7ff2" parent="31abb149:1a282a23f57:-7ff4" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="31abb149:1a282a23f57:-7ff1" parent="31abb149:1a282a23f57:-7ff4" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-2" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="DLSS">
    <BasicBlock id="29dedbf0:1a282b79743:-7fee" parent="0:2:0" interfaceFunctionName="DLSS" blockType="d" dependsOnU="1" dependsOnT="0" simulationFunctionName="dsslti4" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="5" width="1">
        <data line="0" column="0" value="[0.5 0.1; 0 0.8]" />
        <data line="1" column="0" value="[1; 0.5]" />
        <data line="2" column="0" value="[1 0]" />
        <data line="3" column="0" value="0.2" />
        <data line="4" column="0" value="[0; 1]" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="9">
        <data line="0" column="0" realPart="0.5" />
        <data line="0" column="1" realPart="0.0" />
        <data line="0" column="2" realPart="0.1" />
        <data line="0" column="3" realPart="0.8" />
        <data line="0" column="4" realPart="1.0" />
        <data line="0" column="5" realPart="0.5" />
        <data line="0" column="6" realPart="1.0" />
        <data line="0" column="7" realPart="0.0" />
        <data line="0" column="8" realPart="0.2" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="1" width="2">
        <data line="0" column="0" realPart="0.0" />
        <data line="0" column="1" realPart="1.0" />
      </ScilabDouble>
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="29dedbf0:1a282b79743:-7fed" parent="29dedbf0:1a282b79743:-7fee" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="29dedbf0:1a282b79743:-7fec" parent="29dedbf0:1a282b79743:-7fee" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ControlPort id="29dedbf0:1a282b79743:-7feb" parent="29dedbf0:1a282b79743:-7fee" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="DLR">
    <BasicBlock id="29dedbf0:1a282b79743:-7fea" parent="0:2:0" interfaceFunctionName="DLR" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="dsslti4" simulationFunctionType="C_OR_FORTRAN" style="DLR;displayedLabel=$\small\mathsf\frac{0.5+z}{z^{2}-0.3\,z+0.1}$">
      <ScilabString as="exprs" height="2" width="1">
        <data line="0" column="0" value="0.5+z" />
        <data line="1" column="0" value="z^2-0.3*z+0.1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="9">
        <data line="0" column="0" realPart="0.0" />
        <data line="0" column="1" realPart="-0.1" />
        <data line="0" column="2" realPart="1.0" />
        <data line="0" column="3" realPart="0.3" />
        <data line="0" column="4" realPart="0.0" />
        <data line="0" column="5" realPart="1.0" />
        <data line="0" column="6" realPart="0.5" />
        <data line="0" column="7" realPart="1.0" />
        <data line="0" column="8" realPart="0.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="1" width="2">
        <data line="0" column="0" realPart="0.0" />
        <data line="0" column="1" realPart="0.0" />
      </ScilabDouble>
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="29dedbf0:1a282b79743:-7fe9" parent="29dedbf0:1a282b79743:-7fea" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="29dedbf0:1a282b79743:-7fe8" parent="29dedbf0:1a282b79743:-7fea" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ControlPort id="29dedbf0:1a282b79743:-7fe7" parent="29dedbf0:1a282b79743:-7fea" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CLKSPLIT_f">
    <SplitBlock id="29dedbf0:1a282b79743:-7fde" parent="0:2:0" interfaceFunctionName="CLKSPLIT_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="split" simulationFunctionType="DEFAULT" style="">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="600.0" y="0.0" width="40.0" height="40.0" />
    </SplitBlock>
    <ControlPort id="29dedbf0:1a282b79743:-7fdd" parent="29dedbf0:1a282b79743:-7fde" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <CommandPort id="29dedbf0:1a282b79743:-7fdc" parent="29dedbf0:1a282b79743:-7fde" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="-1.0" style="" value="" />
    <CommandPort id="29dedbf0:1a282b79743:-7fdb" parent="29dedbf0:1a282b79743:-7fde" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="-1.0" style="" value="" />
  </Template>
  <Template gui="TIME_f">
    <BasicBlock id="9811524:1a282a5cc6d:-7ffe" parent="0:2:0" interfaceFunctionName="TIME_f" blockType="c" dependsOnU="0" dependsOnT="1" simulationFunctionName="timblk" simulationFunctionType="DEFAULT" style="">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="60.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitOutputPort id="9811524:1a282a5cc6d:-7ffd" parent="9811524:1a282a5cc6d:-7ffe" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="EVTGEN_f">
    <BasicBlock id="9811524:1a282a5cc6d:-7ffa" parent="0:2:0" interfaceFunctionName="EVTGEN_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="trash" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="0.505" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <CommandPort id="9811524:1a282a5cc6d:-7ff9" parent="9811524:1a282a5cc6d:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.505" style="" value="" />
  </Template>
  <Template gui="EVTDLY_c">
    <BasicBlock id="9811524:1a282a5cc6d:-7ff4" parent="0:2:0" interfaceFunctionName="EVTDLY_c" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="evtdly4" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="2" width="1">
        <data line="0" column="0" value="0.07" />
        <data line="1" column="0" value="0.013" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="2">
        <data line="0" column="0" realPart="0.07" />
        <data line="0" column="1" realPart="0.013" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="300.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ControlPort id="9811524:1a282a5cc6d:-7ff3" parent="9811524:1a282a5cc6d:-7ff4" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <CommandPort id="9811524:1a282a5cc6d:-7ff2" parent="9811524:1a282a5cc6d:-7ff4" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.013" style="" value="" />
  </Template>
  <Template gui="GENSQR_f">
    <BasicBlock id="4f5de95a:1a282f897a5:-7ffc" parent="0:2:0" interfaceFunctionName="GENSQR_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="gensqr" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="2.5" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="1" width="1">
        <data line="0" column="0" realPart="2.5" />
      </ScilabDouble>
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitOutputPort id="4f5de95a:1a282f897a5:-7ffb" parent="4f5de95a:1a282f897a5:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ControlPort id="4f5de95a:1a282f897a5:-7ffa" parent="4f5de95a:1a282f897a5:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="DSUPER">
    <SuperBlock id="db9194:1a282b95d1f:-7ffc" parent="0:2:0" interfaceFunctionName="DSUPER" blockType="h" dependsOnU="0" dependsOnT="0" simulationFunctionName="csuper" simulationFunctionType="DEFAULT" style="" value="masked">
      <Array as="exprs" scilabClass="ScilabList">
        <ScilabString height="2" width="1">
          <data line="0" column="0" value="2*w" />
          <data line="1" column="0" value="0.25" />
        </ScilabString>
        <Array scilabClass="ScilabList">
          <ScilabString height="2" width="1">
            <data line="0" column="0" value="K" />
            <data line="1" column="0" value="x0" />
          </ScilabString>
          <ScilabString height="3" width="1">
            <data line="0" column="0" value="Mask" />
            <data line="1" column="0" value="gain K" />
            <data line="2" column="0" value="initial x0" />
          </ScilabString>
          <Array scilabClass="ScilabList">
            <ScilabString height="1" width="1">
              <data line="0" column="0" value="vec" />
            </ScilabString>
            <ScilabDouble height="1" width="1">
              <data line="0" column="0" realPart="1.0" />
            </ScilabDouble>
            <ScilabString height="1" width="1">
              <data line="0" column="0" value="vec" />
            </ScilabString>
            <ScilabDouble height="1" width="1">
              <data line="0" column="0" realPart="1.0" />
            </ScilabDouble>
          </Array>
        </Array>
      </Array>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
      <SuperBlockDiagram as="child" background="-1" gridEnabled="1" title="">
        <Array as="context" scilabClass="String[]" />
        <mxGraphModel as="model">
          <root>
            <mxCell id="db9194:1a282b95d20:-7ffc" />
            <mxCell id="db9194:1a282b95d21:-7ffc" parent="db9194:1a282b95d20:-7ffc" />
            <ExplicitInBlock id="db9194:1a282b95d1f:-7ffb" parent="db9194:1a282b95d21:-7ffc" interfaceFunctionName="IN_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="input" simulationFunctionType="DEFAULT" style="">
              <ScilabString as="exprs" height="3" width="1">
                <data line="0" column="0" value="1" />
                <data line="1" column="0" value="[-1 -2]" />
                <data line="2" column="0" value="-1" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="1" />
              </ScilabInteger>
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="60.0" y="0.0" width="40.0" height="40.0" />
            </ExplicitInBlock>
            <ExplicitOutputPort id="db9194:1a282b95d1f:-7ffa" parent="db9194:1a282b95d1f:-7ffb" ordering="1" initialState="0.0" style="" value="" />
            <BasicBlock id="db9194:1a282b95d1f:-7ff9" parent="db9194:1a282b95d21:-7ffc" interfaceFunctionName="GAINBLK" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="gainblk" simulationFunctionType="C_OR_FORTRAN" style="">
              <ScilabString as="exprs" height="2" width="1">
                <data line="0" column="0" value="K" />
                <data line="1" column="0" value="0" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="1" width="1">
                <data line="0" column="0" realPart="3.0" />
              </ScilabDouble>
              <ScilabDouble as="integerParameters" height="0" width="0" />
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
            </BasicBlock>
            <ExplicitInputPort id="db9194:1a282b95d1f:-7ff8" parent="db9194:1a282b95d1f:-7ff9" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitOutputPort id="db9194:1a282b95d1f:-7ff7" parent="db9194:1a282b95d1f:-7ff9" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
            <BasicBlock id="db9194:1a282b95d1f:-7ff6" parent="db9194:1a282b95d21:-7ffc" interfaceFunctionName="INTEGRAL_m" blockType="c" dependsOnU="0" dependsOnT="1" simulationFunctionName="integral_func" simulationFunctionType="C_OR_FORTRAN" style="">
              <ScilabString as="exprs" height="5" width="1">
                <data line="0" column="0" value="x0" />
                <data line="1" column="0" value="0" />
                <data line="2" column="0" value="0" />
                <data line="3" column="0" value="1" />
                <data line="4" column="0" value="-1" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabDouble as="integerParameters" height="0" width="0" />
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="1" width="1">
                <data line="0" column="0" realPart="0.25" />
              </ScilabDouble>
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
            </BasicBlock>
            <ExplicitInputPort id="db9194:1a282b95d1f:-7ff5" parent="db9194:1a282b95d1f:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
            <ExplicitOutputPort id="db9194:1a282b95d1f:-7ff4" parent="db9194:1a282b95d1f:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
            <ExplicitOutBlock id="db9194:1a282b95d1f:-7ff3" parent="db9194:1a282b95d21:-7ffc" interfaceFunctionName="OUT_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="output" simulationFunctionType="DEFAULT" style="">
              <ScilabString as="exprs" height="1" width="1">
                <data line="0" column="0" value="1" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="1" />
              </ScilabInteger>
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
            </ExplicitOutBlock>
            <ExplicitInputPort id="db9194:1a282b95d1f:-7ff2" parent="db9194:1a282b95d1f:-7ff3" ordering="1" initialState="0.0" style="" value="" />
            <ExplicitLink id="db9194:1a282b95d1f:-7ff1" parent="db9194:1a282b95d21:-7ffc" source="db9194:1a282b95d1f:-7ffa" target="db9194:1a282b95d1f:-7ff8" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="db9194:1a282b95d1f:-7ff0" parent="db9194:1a282b95d21:-7ffc" source="db9194:1a282b95d1f:-7ff7" target="db9194:1a282b95d1f:-7ff5" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="db9194:1a282b95d1f:-7fef" parent="db9194:1a282b95d21:-7ffc" source="db9194:1a282b95d1f:-7ff4" target="db9194:1a282b95d1f:-7ff2" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
          </root>
        </mxGraphModel>
        <mxCell as="defaultParent" id="db9194:1a282b95d21:-7ffc" parent="db9194:1a282b95d20:-7ffc" />
      </SuperBlockDiagram>
    </SuperBlock>
    <ExplicitInputPort id="db9194:1a282b95d1f:-7fee" parent="db9194:1a282b95d1f:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="db9194:1a282b95d1f:-7fed" parent="db9194:1a282b95d1f:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="GAINBLK">
    <BasicBlock id="152498a3:1a282a3e1c5:-7ffa" parent="0:2:0" interfaceFunctionName="GAINBLK" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="gainblk" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="2" width="1">
        <data line="0" column="0" value="k" />
        <data line="1" column="0" value="0" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="3.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7ff9" parent="152498a3:1a282a3e1c5:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7ff8" parent="152498a3:1a282a3e1c5:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="GAIN_f">
    <BasicBlock id="152498a3:1a282a3e1c5:-7ff7" parent="0:2:0" interfaceFunctionName="GAIN_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="gain" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="-2" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="-2.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7ff6" parent="152498a3:1a282a3e1c5:-7ff7" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7ff5" parent="152498a3:1a282a3e1c5:-7ff7" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="GAINBLK_f">
    <BasicBlock id="152498a3:1a282a3e1c5:-7ff4" parent="0:2:0" interfaceFunctionName="GAINBLK_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="gain" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="0.5" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="0.5" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="300.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7ff3" parent="152498a3:1a282a3e1c5:-7ff4" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7ff2" parent="152498a3:1a282a3e1c5:-7ff4" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SUMMATION">
    <Summation id="152498a3:1a282a3e1c5:-7ff1" parent="0:2:0" interfaceFunctionName="SUMMATION" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="summation" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="1" />
        <data line="1" column="0" value="[1;-1]" />
        <data line="2" column="0" value="0" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="0.0" />
      </ScilabDouble>
      <ScilabInteger as="integerParameters" height="1" width="2" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
        <data line="0" column="1" value="-1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="360.0" y="0.0" width="40.0" height="40.0" />
    </Summation>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7ff0" parent="152498a3:1a282a3e1c5:-7ff1" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fef" parent="152498a3:1a282a3e1c5:-7ff1" ordering="2" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fee" parent="152498a3:1a282a3e1c5:-7ff1" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="BIGSOM_f">
    <BigSom id="152498a3:1a282a3e1c5:-7fed" parent="0:2:0" interfaceFunctionName="BIGSOM_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="sum" simulationFunctionType="TYPE_2" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="[2;1]" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="2">
        <data line="0" column="0" realPart="2.0" />
        <data line="0" column="1" realPart="1.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="420.0" y="0.0" width="40.0" height="40.0" />
    </BigSom>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fec" parent="152498a3:1a282a3e1c5:-7fed" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7feb" parent="152498a3:1a282a3e1c5:-7fed" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fea" parent="152498a3:1a282a3e1c5:-7fed" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="PRODUCT">
    <Product id="152498a3:1a282a3e1c5:-7fe9" parent="0:2:0" interfaceFunctionName="PRODUCT" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="product" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="2" width="1">
        <data line="0" column="0" value="[1;-1]" />
        <data line="1" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="0.0" />
      </ScilabDouble>
      <ScilabInteger as="integerParameters" height="1" width="2" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
        <data line="0" column="1" value="-1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="480.0" y="0.0" width="40.0" height="40.0" />
    </Product>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fe8" parent="152498a3:1a282a3e1c5:-7fe9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fe7" parent="152498a3:1a282a3e1c5:-7fe9" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fe6" parent="152498a3:1a282a3e1c5:-7fe9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="PROD_f">
    <RoundBlock id="152498a3:1a282a3e1c5:-7fe5" parent="0:2:0" interfaceFunctionName="PROD_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="prod" simulationFunctionType="TYPE_2" style="">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="540.0" y="0.0" width="40.0" height="40.0" />
    </RoundBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fe4" parent="152498a3:1a282a3e1c5:-7fe5" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fe3" parent="152498a3:1a282a3e1c5:-7fe5" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fe2" parent="152498a3:1a282a3e1c5:-7fe5" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="TrigFun">
    <BasicBlock id="152498a3:1a282a3e1c5:-7fe1" parent="0:2:0" interfaceFunctionName="TrigFun" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="cos_blk" simulationFunctionType="C_OR_FORTRAN" style="TrigFun;displayedLabel=$\mathsf{\tiny\begin{array}{ccc}sin\!\!&amp;\!\!cos\!\!&amp;\!\!tan\\asin\!\!&amp;\!\!acos\!\!&amp;\!\!atan\\sinh\!\!&amp;\!\!cosh\!\!&amp;\!\!tanh\\\!asinh\!\!\!&amp;\!\!acosh\!\!\!&amp;\!\!atanh\\&amp;&amp;\\\multicolumn{3}{c}{\normalsize cos}\end{array}}$">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="cos" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="600.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fe0" parent="152498a3:1a282a3e1c5:-7fe1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fdf" parent="152498a3:1a282a3e1c5:-7fe1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="ABS_VALUE">
    <BasicBlock id="152498a3:1a282a3e1c5:-7fde" parent="0:2:0" interfaceFunctionName="ABS_VALUE" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="absolute_value" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="-1" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="-1" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="660.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fdd" parent="152498a3:1a282a3e1c5:-7fde" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fdc" parent="152498a3:1a282a3e1c5:-7fde" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SIGNUM">
    <BasicBlock id="152498a3:1a282a3e1c5:-7fdb" parent="0:2:0" interfaceFunctionName="SIGNUM" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="signum" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="-1" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="-1" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="720.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fda" parent="152498a3:1a282a3e1c5:-7fdb" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fd9" parent="152498a3:1a282a3e1c5:-7fdb" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="POWBLK_f">
    <BasicBlock id="152498a3:1a282a3e1c5:-7fd8" parent="0:2:0" interfaceFunctionName="POWBLK_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="powblk" simulationFunctionType="DEFAULT" style="POWBLK_f;displayedLabel=$\mathsf{u^{\,2}}$">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="2" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="2" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="780.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fd7" parent="152498a3:1a282a3e1c5:-7fd8" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fd6" parent="152498a3:1a282a3e1c5:-7fd8" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="EXPRESSION">
    <BasicBlock id="152498a3:1a282a3e1c5:-7fd5" parent="0:2:0" interfaceFunctionName="EXPRESSION" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="evaluate_expr" simulationFunctionType="C_OR_FORTRAN" style="EXPRESSION;displayedLabel=$\mathsf\scalebox{0.8}{\begin{array}{c}\mbox{Expression:}\\\scalebox{0.9}{u1^{2}+0.5\,sin(u2)-{\footnotesize\%}pi\,(u1&gt;0)}\end{array}}$">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="2" />
        <data line="1" column="0" value="u1^2+0.5*sin(u2)-%pi*(u1&gt;0)" />
        <data line="2" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="4">
        <data line="0" column="0" realPart="2.0" />
        <data line="0" column="1" realPart="0.5" />
        <data line="0" column="2" realPart="3.141592653589793" />
        <data line="0" column="3" realPart="0.0" />
      </ScilabDouble>
      <ScilabInteger as="integerParameters" height="1" width="28" intPrecision="sci_int32">
        <data line="0" column="0" value="2" />
        <data line="0" column="1" value="1" />
        <data line="0" column="2" value="6" />
        <data line="0" column="3" value="1" />
        <data line="0" column="4" value="5" />
        <data line="0" column="5" value="15" />
        <data line="0" column="6" value="6" />
        <data line="0" column="7" value="2" />
        <data line="0" column="8" value="2" />
        <data line="0" column="9" value="2" />
        <data line="0" column="10" value="5" />
        <data line="0" column="11" value="101" />
        <data line="0" column="12" value="5" />
        <data line="0" column="13" value="3" />
        <data line="0" column="14" value="5" />
        <data line="0" column="15" value="1" />
        <data line="0" column="16" value="6" />
        <data line="0" column="17" value="3" />
        <data line="0" column="18" value="2" />
        <data line="0" column="19" value="1" />
        <data line="0" column="20" value="6" />
        <data line="0" column="21" value="4" />
        <data line="0" column="22" value="5" />
        <data line="0" column="23" value="18" />
        <data line="0" column="24" value="5" />
        <data line="0" column="25" value="3" />
        <data line="0" column="26" value="5" />
        <data line="0" column="27" value="2" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="840.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fd4" parent="152498a3:1a282a3e1c5:-7fd5" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fd3" parent="152498a3:1a282a3e1c5:-7fd5" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fd2" parent="152498a3:1a282a3e1c5:-7fd5" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SUM_f">
    <RoundBlock id="152498a3:1a282a3e1c5:-7fd1" parent="0:2:0" interfaceFunctionName="SUM_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="plusblk" simulationFunctionType="TYPE_2" style="">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="900.0" y="0.0" width="40.0" height="40.0" />
    </RoundBlock>
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fd0" parent="152498a3:1a282a3e1c5:-7fd1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fcf" parent="152498a3:1a282a3e1c5:-7fd1" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="152498a3:1a282a3e1c5:-7fce" parent="152498a3:1a282a3e1c5:-7fd1" ordering="3" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="152498a3:1a282a3e1c5:-7fcd" parent="152498a3:1a282a3e1c5:-7fd1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SINBLK_f">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7ff6" parent="0:2:0" interfaceFunctionName="SINBLK_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="sinblk" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value=" " />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7ff5" parent="-23b3ec8a:1a282bd667d:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7ff4" parent="-23b3ec8a:1a282bd667d:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="COSBLK_f">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7ff3" parent="0:2:0" interfaceFunctionName="COSBLK_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="cosblk" simulationFunctionType="DEFAULT" style="">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="300.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7ff2" parent="-23b3ec8a:1a282bd667d:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7ff1" parent="-23b3ec8a:1a282bd667d:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="TANBLK_f">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7ff0" parent="0:2:0" interfaceFunctionName="TANBLK_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="tanblk" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="-1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="360.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7fef" parent="-23b3ec8a:1a282bd667d:-7ff0" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7fee" parent="-23b3ec8a:1a282bd667d:-7ff0" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="ABSBLK_f">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7fed" parent="0:2:0" interfaceFunctionName="ABSBLK_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="absblk" simulationFunctionType="TYPE_1" style="">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="420.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7fec" parent="-23b3ec8a:1a282bd667d:-7fed" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7feb" parent="-23b3ec8a:1a282bd667d:-7fed" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SQRT">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7fea" parent="0:2:0" interfaceFunctionName="SQRT" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="mat_sqrt" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="480.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7fe9" parent="-23b3ec8a:1a282bd667d:-7fea" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7fe8" parent="-23b3ec8a:1a282bd667d:-7fea" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="INVBLK">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7fe7" parent="0:2:0" interfaceFunctionName="INVBLK" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="invblk4" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="0.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="540.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7fe6" parent="-23b3ec8a:1a282bd667d:-7fe7" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7fe5" parent="-23b3ec8a:1a282bd667d:-7fe7" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="EXPBLK_m">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7fe4" parent="0:2:0" interfaceFunctionName="EXPBLK_m" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="expblk_m" simulationFunctionType="C_OR_FORTRAN" style="EXPBLK_m;displayedLabel=$\mathsf{{2}^{\,\large u}}$">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="2" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="2.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="600.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7fe3" parent="-23b3ec8a:1a282bd667d:-7fe4" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7fe2" parent="-23b3ec8a:1a282bd667d:-7fe4" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="LOGBLK_f">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7fe1" parent="0:2:0" interfaceFunctionName="LOGBLK_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="logblk" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="10" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="10.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="660.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7fe0" parent="-23b3ec8a:1a282bd667d:-7fe1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7fdf" parent="-23b3ec8a:1a282bd667d:-7fe1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="DOLLAR_m">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7fde" parent="0:2:0" interfaceFunctionName="DOLLAR_m" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="dollar4" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="2" width="1">
        <data line="0" column="0" value="0.5" />
        <data line="1" column="0" value="0" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="1" width="1">
        <data line="0" column="0" realPart="0.5" />
      </ScilabDouble>
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="720.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7fdd" parent="-23b3ec8a:1a282bd667d:-7fde" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7fdc" parent="-23b3ec8a:1a282bd667d:-7fde" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ControlPort id="-23b3ec8a:1a282bd667d:-7fdb" parent="-23b3ec8a:1a282bd667d:-7fde" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="DOLLAR">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7fda" parent="0:2:0" interfaceFunctionName="DOLLAR" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="dollar4" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="2" width="1">
        <data line="0" column="0" value="-0.5" />
        <data line="1" column="0" value="0" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="1" width="1">
        <data line="0" column="0" realPart="-0.5" />
      </ScilabDouble>
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="780.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7fd9" parent="-23b3ec8a:1a282bd667d:-7fda" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7fd8" parent="-23b3ec8a:1a282bd667d:-7fda" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ControlPort id="-23b3ec8a:1a282bd667d:-7fd7" parent="-23b3ec8a:1a282bd667d:-7fda" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="DOLLAR_f">
    <BasicBlock id="-23b3ec8a:1a282bd667d:-7fd6" parent="0:2:0" interfaceFunctionName="DOLLAR_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="dollar" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="2" width="1">
        <data line="0" column="0" value="1" />
        <data line="1" column="0" value="0" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="1" width="1">
        <data line="0" column="0" realPart="1.0" />
      </ScilabDouble>
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="840.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-23b3ec8a:1a282bd667d:-7fd5" parent="-23b3ec8a:1a282bd667d:-7fd6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-23b3ec8a:1a282bd667d:-7fd4" parent="-23b3ec8a:1a282bd667d:-7fd6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ControlPort id="-23b3ec8a:1a282bd667d:-7fd3" parent="-23b3ec8a:1a282bd667d:-7fd6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SATURATION">
    <BasicBlock id="-6665d3d3:1a282a2d179:-7ffa" parent="0:2:0" interfaceFunctionName="SATURATION" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="satur" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="0.5" />
        <data line="1" column="0" value="-0.3" />
        <data line="2" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="2">
        <data line="0" column="0" realPart="0.5" />
        <data line="0" column="1" realPart="-0.3" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="2" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-6665d3d3:1a282a2d179:-7ff9" parent="-6665d3d3:1a282a2d179:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-6665d3d3:1a282a2d179:-7ff8" parent="-6665d3d3:1a282a2d179:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="DEADBAND">
    <BasicBlock id="-6665d3d3:1a282a2d179:-7ff7" parent="0:2:0" interfaceFunctionName="DEADBAND" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="deadband" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="0.5" />
        <data line="1" column="0" value="-0.4" />
        <data line="2" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="2">
        <data line="0" column="0" realPart="0.5" />
        <data line="0" column="1" realPart="-0.4" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="2" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-6665d3d3:1a282a2d179:-7ff6" parent="-6665d3d3:1a282a2d179:-7ff7" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-6665d3d3:1a282a2d179:-7ff5" parent="-6665d3d3:1a282a2d179:-7ff7" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="RELATIONALOP">
    <BasicBlock id="-6665d3d3:1a282a2d179:-7ff4" parent="0:2:0" interfaceFunctionName="RELATIONALOP" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="relational_op" simulationFunctionType="C_OR_FORTRAN" style="fontSize=13;fontStyle=1;displayedLabel=$\Large\lt$">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="2" />
        <data line="1" column="0" value="1" />
        <data line="2" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="2" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="300.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-6665d3d3:1a282a2d179:-7ff3" parent="-6665d3d3:1a282a2d179:-7ff4" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="-6665d3d3:1a282a2d179:-7ff2" parent="-6665d3d3:1a282a2d179:-7ff4" ordering="2" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-6665d3d3:1a282a2d179:-7ff1" parent="-6665d3d3:1a282a2d179:-7ff4" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="LOGICAL_OP">
    <BasicBlock id="-6665d3d3:1a282a2d179:-7ff0" parent="0:2:0" interfaceFunctionName="LOGICAL_OP" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="logicalop" simulationFunctionType="C_OR_FORTRAN" style="blockWithLabel;displayedLabel=OR">
      <ScilabString as="exprs" height="4" width="1">
        <data line="0" column="0" value="2" />
        <data line="1" column="0" value="1" />
        <data line="2" column="0" value="1" />
        <data line="3" column="0" value="0" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="360.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-6665d3d3:1a282a2d179:-7fef" parent="-6665d3d3:1a282a2d179:-7ff0" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="-6665d3d3:1a282a2d179:-7fee" parent="-6665d3d3:1a282a2d179:-7ff0" ordering="2" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-6665d3d3:1a282a2d179:-7fed" parent="-6665d3d3:1a282a2d179:-7ff0" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SWITCH2_m">
    <BasicBlock id="-6665d3d3:1a282a2d179:-7fec" parent="0:2:0" interfaceFunctionName="SWITCH2_m" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="switch2_m" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="4" width="1">
        <data line="0" column="0" value="1" />
        <data line="1" column="0" value="0" />
        <data line="2" column="0" value="0.1" />
        <data line="3" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="0.1" />
      </ScilabDouble>
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="420.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="-6665d3d3:1a282a2d179:-7feb" parent="-6665d3d3:1a282a2d179:-7fec" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="-6665d3d3:1a282a2d179:-7fea" parent="-6665d3d3:1a282a2d179:-7fec" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="-6665d3d3:1a282a2d179:-7fe9" parent="-6665d3d3:1a282a2d179:-7fec" ordering="3" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-6665d3d3:1a282a2d179:-7fe8" parent="-6665d3d3:1a282a2d179:-7fec" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CSCOPE">
    <BasicBlock id="2cc54c9e:1a282a26fed:-7ff9" parent="0:2:0" interfaceFunctionName="CSCOPE" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="cscope" simulationFunctionType="C_OR_FORTRAN" style="CSCOPE;verticalLabelPosition=bottom;verticalAlign=top;spacing=2;displayedLabel=">
      <ScilabString as="exprs" height="10" width="1">
        <data line="0" column="0" value="1 3 5 7 9 11 13 15" />
        <data line="1" column="0" value="-1" />
        <data line="2" column="0" value="[]" />
        <data line="3" column="0" value="[600;400]" />
        <data line="4" column="0" value="-15" />
        <data line="5" column="0" value="15" />
        <data line="6" column="0" value="30" />
        <data line="7" column="0" value="20" />
        <data line="8" column="0" value="0" />
        <data line="9" column="0" value="" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="4">
        <data line="0" column="0" realPart="0.0" />
        <data line="0" column="1" realPart="-15.0" />
        <data line="0" column="2" realPart="15.0" />
        <data line="0" column="3" realPart="30.0" />
      </ScilabDouble>
      <ScilabInteger as="integerParameters" height="1" width="15" intPrecision="sci_int32">
        <data line="0" column="0" value="-1" />
        <data line="0" column="1" value="1" />
        <data line="0" column="2" value="20" />
        <data line="0" column="3" value="1" />
        <data line="0" column="4" value="3" />
        <data line="0" column="5" value="5" />
        <data line="0" column="6" value="7" />
        <data line="0" column="7" value="9" />
        <data line="0" column="8" value="11" />
        <data line="0" column="9" value="13" />
        <data line="0" column="10" value="15" />
        <data line="0" column="11" value="-1" />
        <data line="0" column="12" value="-1" />
        <data line="0" column="13" value="600" />
        <data line="0" column="14" value="400" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="2cc54c9e:1a282a26fed:-7ff8" parent="2cc54c9e:1a282a26fed:-7ff9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ControlPort id="2cc54c9e:1a282a26fed:-7ff7" parent="2cc54c9e:1a282a26fed:-7ff9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CMSCOPE">
    <BasicBlock id="2cc54c9e:1a282a26fed:-7ff6" parent="0:2:0" interfaceFunctionName="CMSCOPE" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="cmscope" simulationFunctionType="C_OR_FORTRAN" style="CMSCOPE;verticalLabelPosition=bottom;verticalAlign=top;spacing=2;displayedLabel=">
      <ScilabString as="exprs" height="11" width="1">
        <data line="0" column="0" value="1 1" />
        <data line="1" column="0" value="1 3 5 7 9 11 13 15" />
        <data line="2" column="0" value="-1" />
        <data line="3" column="0" value="[]" />
        <data line="4" column="0" value="[]" />
        <data line="5" column="0" value="-1 -5" />
        <data line="6" column="0" value="1 5" />
        <data line="7" column="0" value="30 30" />
        <data line="8" column="0" value="20" />
        <data line="9" column="0" value="0" />
        <data line="10" column="0" value="" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="7">
        <data line="0" column="0" realPart="0.0" />
        <data line="0" column="1" realPart="30.0" />
        <data line="0" column="2" realPart="30.0" />
        <data line="0" column="3" realPart="-1.0" />
        <data line="0" column="4" realPart="1.0" />
        <data line="0" column="5" realPart="-5.0" />
        <data line="0" column="6" realPart="5.0" />
      </ScilabDouble>
      <ScilabInteger as="integerParameters" height="1" width="12" intPrecision="sci_int32">
        <data line="0" column="0" value="-1" />
        <data line="0" column="1" value="2" />
        <data line="0" column="2" value="20" />
        <data line="0" column="3" value="-1" />
        <data line="0" column="4" value="-1" />
        <data line="0" column="5" value="-1" />
        <data line="0" column="6" value="-1" />
        <data line="0" column="7" value="1" />
        <data line="0" column="8" value="1" />
        <data line="0" column="9" value="1" />
        <data line="0" column="10" value="3" />
        <data line="0" column="11" value="0" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitInputPort id="2cc54c9e:1a282a26fed:-7ff5" parent="2cc54c9e:1a282a26fed:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="2cc54c9e:1a282a26fed:-7ff4" parent="2cc54c9e:1a282a26fed:-7ff6" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ControlPort id="2cc54c9e:1a282a26fed:-7ff3" parent="2cc54c9e:1a282a26fed:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="AFFICH_m">
    <AfficheBlock id="2cc54c9e:1a282a26fed:-7ff2" parent="0:2:0" interfaceFunctionName="AFFICH_m" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="affich2" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="7" width="1">
        <data line="0" column="0" value="[1,1]" />
        <data line="1" column="0" value="1" />
        <data line="2" column="0" value="1" />
        <data line="3" column="0" value="1" />
        <data line="4" column="0" value="5" />
        <data line="5" column="0" value="1" />
        <data line="6" column="0" value="0" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="6" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
        <data line="0" column="1" value="1" />
        <data line="0" column="2" value="1" />
        <data line="0" column="3" value="5" />
        <data line="0" column="4" value="1" />
        <data line="0" column="5" value="1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="1" width="7">
        <data line="0" column="0" realPart="-1.0" />
        <data line="0" column="1" realPart="0.0" />
        <data line="0" column="2" realPart="0.0" />
        <data line="0" column="3" realPart="1.0" />
        <data line="0" column="4" realPart="1.0" />
        <data line="0" column="5" realPart="0.0" />
        <data line="0" column="6" realPart="0.0" />
      </ScilabDouble>
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="300.0" y="0.0" width="40.0" height="40.0" />
    </AfficheBlock>
    <ExplicitInputPort id="2cc54c9e:1a282a26fed:-7ff1" parent="2cc54c9e:1a282a26fed:-7ff2" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ControlPort id="2cc54c9e:1a282a26fed:-7ff0" parent="2cc54c9e:1a282a26fed:-7ff2" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CONST">
    <BasicBlock id="-40e35737:1a282a27f17:-7ffe" parent="0:2:0" interfaceFunctionName="CONST" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="cstblk4" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="-1.5" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="-1.5" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="60.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitOutputPort id="-40e35737:1a282a27f17:-7ffd" parent="-40e35737:1a282a27f17:-7ffe" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CONST_f">
    <BasicBlock id="-40e35737:1a282a27f17:-7ffc" parent="0:2:0" interfaceFunctionName="CONST_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="cstblk" simulationFunctionType="TYPE_1" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="3" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="1">
        <data line="0" column="0" realPart="3.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitOutputPort id="-40e35737:1a282a27f17:-7ffb" parent="-40e35737:1a282a27f17:-7ffc" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="RAMP">
    <BasicBlock id="-40e35737:1a282a27f17:-7ff6" parent="0:2:0" interfaceFunctionName="RAMP" blockType="c" dependsOnU="0" dependsOnT="1" simulationFunctionName="ramp" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="2" />
        <data line="1" column="0" value="0.5" />
        <data line="2" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="3">
        <data line="0" column="0" realPart="2.0" />
        <data line="0" column="1" realPart="0.5" />
        <data line="0" column="2" realPart="1.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="300.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitOutputPort id="-40e35737:1a282a27f17:-7ff5" parent="-40e35737:1a282a27f17:-7ff6" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="STEP_FUNCTION">
    <BasicBlock id="-40e35737:1a282a27f17:-7ff4" parent="0:2:0" interfaceFunctionName="STEP_FUNCTION" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="csuper" simulationFunctionType="DEFAULT" style="">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="360.0" y="0.0" width="40.0" height="40.0" />
      <SuperBlockDiagram as="child" background="-1" gridEnabled="1" title="">
        <Array as="context" scilabClass="String[]" />
        <mxGraphModel as="model">
          <root>
            <mxCell id="-40e35737:1a282a27f18:-7ff4" />
            <mxCell id="-40e35737:1a282a27f19:-7ff4" parent="-40e35737:1a282a27f18:-7ff4" />
            <BasicBlock id="-40e35737:1a282a27f17:-7ff3" parent="-40e35737:1a282a27f19:-7ff4" interfaceFunctionName="STEP" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="step_func" simulationFunctionType="C_OR_FORTRAN" style="">
              <ScilabString as="exprs" height="3" width="1">
                <data line="0" column="0" value="1" />
                <data line="1" column="0" value="0" />
                <data line="2" column="0" value="1" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="1" width="2">
                <data line="0" column="0" realPart="0.0" />
                <data line="0" column="1" realPart="1.0" />
              </ScilabDouble>
              <ScilabDouble as="integerParameters" height="0" width="0" />
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="0.0" y="0.0" width="40.0" height="40.0" />
            </BasicBlock>
            <ExplicitOutputPort id="-40e35737:1a282a27f17:-7ff2" parent="-40e35737:1a282a27f17:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
            <ControlPort id="-40e35737:1a282a27f17:-7ff1" parent="-40e35737:1a282a27f17:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
            <CommandPort id="-40e35737:1a282a27f17:-7ff0" parent="-40e35737:1a282a27f17:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="1.0" style="" value="" />
            <ExplicitOutBlock id="-40e35737:1a282a27f17:-7fef" parent="-40e35737:1a282a27f19:-7ff4" interfaceFunctionName="OUT_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="output" simulationFunctionType="DEFAULT" style="">
              <ScilabString as="exprs" height="1" width="1">
                <data line="0" column="0" value="1" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="1" />
              </ScilabInteger>
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="80.0" y="10.0" width="20.0" height="20.0" />
            </ExplicitOutBlock>
            <ExplicitInputPort id="-40e35737:1a282a27f17:-7fee" parent="-40e35737:1a282a27f17:-7fef" ordering="1" initialState="0.0" style="" value="" />
            <ExplicitLink id="-40e35737:1a282a27f17:-7fed" parent="-40e35737:1a282a27f19:-7ff4" source="-40e35737:1a282a27f17:-7ff2" target="-40e35737:1a282a27f17:-7fee" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <CommandControlLink id="-40e35737:1a282a27f17:-7fec" parent="-40e35737:1a282a27f19:-7ff4" source="-40e35737:1a282a27f17:-7ff0" target="-40e35737:1a282a27f17:-7ff1" style="" value="">
              <mxGeometry as="geometry">
                <mxPoint as="sourcePoint" x="0.0" y="0.0" />
                <Array as="points">
                  <mxPoint x="20.0" y="-20.0" />
                  <mxPoint x="-20.0" y="-20.0" />
                  <mxPoint x="-20.0" y="60.0" />
                  <mxPoint x="20.0" y="60.0" />
                </Array>
                <mxPoint as="targetPoint" x="1.0" y="1.0" />
              </mxGeometry>
            </CommandControlLink>
          </root>
        </mxGraphModel>
        <mxCell as="defaultParent" id="-40e35737:1a282a27f19:-7ff4" parent="-40e35737:1a282a27f18:-7ff4" />
      </SuperBlockDiagram>
    </BasicBlock>
    <ExplicitOutputPort id="-40e35737:1a282a27f17:-7feb" parent="-40e35737:1a282a27f17:-7ff4" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="SUPER_f">
    <SuperBlock id="-15a64cb1:1a282a44eb2:-7ffa" parent="0:2:0" interfaceFunctionName="SUPER_f" blockType="h" dependsOnU="0" dependsOnT="0" simulationFunctionName="super" simulationFunctionType="DEFAULT" style="" value="controller">
      <ScilabDouble as="exprs" height="0" width="0" />
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
      <SuperBlockDiagram as="child" background="-1" gridEnabled="1" title="">
        <Array as="context" scilabClass="String[]" />
        <mxGraphModel as="model">
          <root>
            <mxCell id="-15a64cb1:1a282a44eb3:-7ffa" />
            <mxCell id="-15a64cb1:1a282a44eb4:-7ffa" parent="-15a64cb1:1a282a44eb3:-7ffa" />
            <ExplicitInBlock id="-15a64cb1:1a282a44eb2:-7ff9" parent="-15a64cb1:1a282a44eb4:-7ffa" interfaceFunctionName="IN_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="input" simulationFunctionType="DEFAULT" style="">
              <ScilabString as="exprs" height="3" width="1">
                <data line="0" column="0" value="1" />
                <data line="1" column="0" value="[-1 -2]" />
                <data line="2" column="0" value="-1" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="1" />
              </ScilabInteger>
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="60.0" y="0.0" width="40.0" height="40.0" />
            </ExplicitInBlock>
            <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7ff8" parent="-15a64cb1:1a282a44eb2:-7ff9" ordering="1" initialState="0.0" style="" value="" />
            <ExplicitInBlock id="-15a64cb1:1a282a44eb2:-7ff7" parent="-15a64cb1:1a282a44eb4:-7ffa" interfaceFunctionName="IN_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="input" simulationFunctionType="DEFAULT" style="">
              <ScilabString as="exprs" height="3" width="1">
                <data line="0" column="0" value="2" />
                <data line="1" column="0" value="[-1 -2]" />
                <data line="2" column="0" value="-1" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="2" />
              </ScilabInteger>
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
            </ExplicitInBlock>
            <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7ff6" parent="-15a64cb1:1a282a44eb2:-7ff7" ordering="1" initialState="0.0" style="" value="" />
            <Summation id="-15a64cb1:1a282a44eb2:-7ff5" parent="-15a64cb1:1a282a44eb4:-7ffa" interfaceFunctionName="SUMMATION" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="summation" simulationFunctionType="C_OR_FORTRAN" style="">
              <ScilabString as="exprs" height="3" width="1">
                <data line="0" column="0" value="1" />
                <data line="1" column="0" value="[1;-1]" />
                <data line="2" column="0" value="0" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="1" width="1">
                <data line="0" column="0" realPart="0.0" />
              </ScilabDouble>
              <ScilabInteger as="integerParameters" height="1" width="2" intPrecision="sci_int32">
                <data line="0" column="0" value="1" />
                <data line="0" column="1" value="-1" />
              </ScilabInteger>
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
            </Summation>
            <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7ff4" parent="-15a64cb1:1a282a44eb2:-7ff5" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7ff3" parent="-15a64cb1:1a282a44eb2:-7ff5" ordering="2" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7ff2" parent="-15a64cb1:1a282a44eb2:-7ff5" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
            <SuperBlock id="-15a64cb1:1a282a44eb2:-7ff1" parent="-15a64cb1:1a282a44eb4:-7ffa" interfaceFunctionName="SUPER_f" blockType="h" dependsOnU="0" dependsOnT="0" simulationFunctionName="super" simulationFunctionType="DEFAULT" style="" value="plant">
              <ScilabDouble as="exprs" height="0" width="0" />
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabDouble as="integerParameters" height="0" width="0" />
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
              <SuperBlockDiagram as="child" background="-1" gridEnabled="1" title="">
                <Array as="context" scilabClass="String[]" />
                <mxGraphModel as="model">
                  <root>
                    <mxCell id="-15a64cb1:1a282a44eb3:-7ff1" />
                    <mxCell id="-15a64cb1:1a282a44eb4:-7ff1" parent="-15a64cb1:1a282a44eb3:-7ff1" />
                    <ExplicitInBlock id="-15a64cb1:1a282a44eb2:-7ff0" parent="-15a64cb1:1a282a44eb4:-7ff1" interfaceFunctionName="IN_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="input" simulationFunctionType="DEFAULT" style="">
                      <ScilabString as="exprs" height="3" width="1">
                        <data line="0" column="0" value="1" />
                        <data line="1" column="0" value="[-1 -2]" />
                        <data line="2" column="0" value="-1" />
                      </ScilabString>
                      <ScilabDouble as="realParameters" height="0" width="0" />
                      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="1" />
                      </ScilabInteger>
                      <Array as="objectsParameters" scilabClass="ScilabList" />
                      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="0" />
                      </ScilabInteger>
                      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="0" />
                      </ScilabInteger>
                      <ScilabDouble as="state" height="0" width="0" />
                      <ScilabDouble as="dState" height="0" width="0" />
                      <Array as="oDState" scilabClass="ScilabList" />
                      <Array as="equations" scilabClass="ScilabList" />
                      <mxGeometry as="geometry" x="60.0" y="0.0" width="40.0" height="40.0" />
                    </ExplicitInBlock>
                    <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fef" parent="-15a64cb1:1a282a44eb2:-7ff0" ordering="1" initialState="0.0" style="" value="" />
                    <BasicBlock id="-15a64cb1:1a282a44eb2:-7fee" parent="-15a64cb1:1a282a44eb4:-7ff1" interfaceFunctionName="GAINBLK" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="gainblk" simulationFunctionType="C_OR_FORTRAN" style="">
                      <ScilabString as="exprs" height="2" width="1">
                        <data line="0" column="0" value="k" />
                        <data line="1" column="0" value="0" />
                      </ScilabString>
                      <ScilabDouble as="realParameters" height="1" width="1">
                        <data line="0" column="0" realPart="2.0" />
                      </ScilabDouble>
                      <ScilabDouble as="integerParameters" height="0" width="0" />
                      <Array as="objectsParameters" scilabClass="ScilabList" />
                      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="0" />
                      </ScilabInteger>
                      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="0" />
                      </ScilabInteger>
                      <ScilabDouble as="state" height="0" width="0" />
                      <ScilabDouble as="dState" height="0" width="0" />
                      <Array as="oDState" scilabClass="ScilabList" />
                      <Array as="equations" scilabClass="ScilabList" />
                      <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
                    </BasicBlock>
                    <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fed" parent="-15a64cb1:1a282a44eb2:-7fee" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
                    <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fec" parent="-15a64cb1:1a282a44eb2:-7fee" ordering="1" dataType="REAL_MATRIX" dataColumns="-2" dataLines="-1" initialState="0.0" style="" value="" />
                    <BasicBlock id="-15a64cb1:1a282a44eb2:-7feb" parent="-15a64cb1:1a282a44eb4:-7ff1" interfaceFunctionName="INTEGRAL_m" blockType="c" dependsOnU="0" dependsOnT="1" simulationFunctionName="integral_func" simulationFunctionType="C_OR_FORTRAN" style="">
                      <ScilabString as="exprs" height="5" width="1">
                        <data line="0" column="0" value="x0" />
                        <data line="1" column="0" value="0" />
                        <data line="2" column="0" value="0" />
                        <data line="3" column="0" value="1" />
                        <data line="4" column="0" value="-1" />
                      </ScilabString>
                      <ScilabDouble as="realParameters" height="0" width="0" />
                      <ScilabDouble as="integerParameters" height="0" width="0" />
                      <Array as="objectsParameters" scilabClass="ScilabList" />
                      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="0" />
                      </ScilabInteger>
                      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="0" />
                      </ScilabInteger>
                      <ScilabDouble as="state" height="1" width="1">
                        <data line="0" column="0" realPart="0.5" />
                      </ScilabDouble>
                      <ScilabDouble as="dState" height="0" width="0" />
                      <Array as="oDState" scilabClass="ScilabList" />
                      <Array as="equations" scilabClass="ScilabList" />
                      <mxGeometry as="geometry" x="180.0" y="0.0" width="40.0" height="40.0" />
                    </BasicBlock>
                    <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fea" parent="-15a64cb1:1a282a44eb2:-7feb" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
                    <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fe9" parent="-15a64cb1:1a282a44eb2:-7feb" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
                    <ExplicitOutBlock id="-15a64cb1:1a282a44eb2:-7fe8" parent="-15a64cb1:1a282a44eb4:-7ff1" interfaceFunctionName="OUT_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="output" simulationFunctionType="DEFAULT" style="">
                      <ScilabString as="exprs" height="1" width="1">
                        <data line="0" column="0" value="1" />
                      </ScilabString>
                      <ScilabDouble as="realParameters" height="0" width="0" />
                      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="1" />
                      </ScilabInteger>
                      <Array as="objectsParameters" scilabClass="ScilabList" />
                      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="0" />
                      </ScilabInteger>
                      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                        <data line="0" column="0" value="0" />
                      </ScilabInteger>
                      <ScilabDouble as="state" height="0" width="0" />
                      <ScilabDouble as="dState" height="0" width="0" />
                      <Array as="oDState" scilabClass="ScilabList" />
                      <Array as="equations" scilabClass="ScilabList" />
                      <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
                    </ExplicitOutBlock>
                    <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fe7" parent="-15a64cb1:1a282a44eb2:-7fe8" ordering="1" initialState="0.0" style="" value="" />
                    <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fe6" parent="-15a64cb1:1a282a44eb4:-7ff1" source="-15a64cb1:1a282a44eb2:-7fef" target="-15a64cb1:1a282a44eb2:-7fed" style="" value="">
                      <mxGeometry as="geometry">
                        <Array as="points" />
                      </mxGeometry>
                    </ExplicitLink>
                    <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fe5" parent="-15a64cb1:1a282a44eb4:-7ff1" source="-15a64cb1:1a282a44eb2:-7fec" target="-15a64cb1:1a282a44eb2:-7fea" style="" value="">
                      <mxGeometry as="geometry">
                        <Array as="points" />
                      </mxGeometry>
                    </ExplicitLink>
                    <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fe4" parent="-15a64cb1:1a282a44eb4:-7ff1" source="-15a64cb1:1a282a44eb2:-7fe9" target="-15a64cb1:1a282a44eb2:-7fe7" style="" value="">
                      <mxGeometry as="geometry">
                        <Array as="points" />
                      </mxGeometry>
                    </ExplicitLink>
                  </root>
                </mxGraphModel>
                <mxCell as="defaultParent" id="-15a64cb1:1a282a44eb4:-7ff1" parent="-15a64cb1:1a282a44eb3:-7ff1" />
              </SuperBlockDiagram>
            </SuperBlock>
            <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fe3" parent="-15a64cb1:1a282a44eb2:-7ff1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fe2" parent="-15a64cb1:1a282a44eb2:-7ff1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <BigSom id="-15a64cb1:1a282a44eb2:-7fe1" parent="-15a64cb1:1a282a44eb4:-7ffa" interfaceFunctionName="BIGSOM_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="sum" simulationFunctionType="TYPE_2" style="">
              <ScilabString as="exprs" height="1" width="1">
                <data line="0" column="0" value="[1;1]" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="1" width="2">
                <data line="0" column="0" realPart="1.0" />
                <data line="0" column="1" realPart="1.0" />
              </ScilabDouble>
              <ScilabDouble as="integerParameters" height="0" width="0" />
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="300.0" y="0.0" width="40.0" height="40.0" />
            </BigSom>
            <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fe0" parent="-15a64cb1:1a282a44eb2:-7fe1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fdf" parent="-15a64cb1:1a282a44eb2:-7fe1" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fde" parent="-15a64cb1:1a282a44eb2:-7fe1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitOutBlock id="-15a64cb1:1a282a44eb2:-7fdd" parent="-15a64cb1:1a282a44eb4:-7ffa" interfaceFunctionName="OUT_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="output" simulationFunctionType="DEFAULT" style="">
              <ScilabString as="exprs" height="1" width="1">
                <data line="0" column="0" value="1" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="1" />
              </ScilabInteger>
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="360.0" y="0.0" width="40.0" height="40.0" />
            </ExplicitOutBlock>
            <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fdc" parent="-15a64cb1:1a282a44eb2:-7fdd" ordering="1" initialState="0.0" style="" value="" />
            <ExplicitOutBlock id="-15a64cb1:1a282a44eb2:-7fdb" parent="-15a64cb1:1a282a44eb4:-7ffa" interfaceFunctionName="OUT_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="output" simulationFunctionType="DEFAULT" style="">
              <ScilabString as="exprs" height="1" width="1">
                <data line="0" column="0" value="2" />
              </ScilabString>
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="2" />
              </ScilabInteger>
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="420.0" y="0.0" width="40.0" height="40.0" />
            </ExplicitOutBlock>
            <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fda" parent="-15a64cb1:1a282a44eb2:-7fdb" ordering="1" initialState="0.0" style="" value="" />
            <SplitBlock id="-15a64cb1:1a282a44eb2:-7fd9" parent="-15a64cb1:1a282a44eb4:-7ffa" interfaceFunctionName="SPLIT_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="lsplit" simulationFunctionType="DEFAULT" style="">
              <ScilabDouble as="exprs" height="0" width="0" />
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabDouble as="integerParameters" height="0" width="0" />
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="480.0" y="0.0" width="40.0" height="40.0" />
            </SplitBlock>
            <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fd8" parent="-15a64cb1:1a282a44eb2:-7fd9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fd7" parent="-15a64cb1:1a282a44eb2:-7fd9" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fd6" parent="-15a64cb1:1a282a44eb2:-7fd9" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <SplitBlock id="-15a64cb1:1a282a44eb2:-7fd5" parent="-15a64cb1:1a282a44eb4:-7ffa" interfaceFunctionName="SPLIT_f" blockType="c" dependsOnU="1" dependsOnT="0" simulationFunctionName="lsplit" simulationFunctionType="DEFAULT" style="">
              <ScilabDouble as="exprs" height="0" width="0" />
              <ScilabDouble as="realParameters" height="0" width="0" />
              <ScilabDouble as="integerParameters" height="0" width="0" />
              <Array as="objectsParameters" scilabClass="ScilabList" />
              <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
                <data line="0" column="0" value="0" />
              </ScilabInteger>
              <ScilabDouble as="state" height="0" width="0" />
              <ScilabDouble as="dState" height="0" width="0" />
              <Array as="oDState" scilabClass="ScilabList" />
              <Array as="equations" scilabClass="ScilabList" />
              <mxGeometry as="geometry" x="720.0" y="0.0" width="40.0" height="40.0" />
            </SplitBlock>
            <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fd4" parent="-15a64cb1:1a282a44eb2:-7fd5" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fd3" parent="-15a64cb1:1a282a44eb2:-7fd5" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fd2" parent="-15a64cb1:1a282a44eb2:-7fd5" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
            <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fd1" parent="-15a64cb1:1a282a44eb4:-7ffa" source="-15a64cb1:1a282a44eb2:-7ff8" target="-15a64cb1:1a282a44eb2:-7fd8" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fd0" parent="-15a64cb1:1a282a44eb4:-7ffa" source="-15a64cb1:1a282a44eb2:-7fd7" target="-15a64cb1:1a282a44eb2:-7ff4" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fcf" parent="-15a64cb1:1a282a44eb4:-7ffa" source="-15a64cb1:1a282a44eb2:-7fd6" target="-15a64cb1:1a282a44eb2:-7fe0" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fce" parent="-15a64cb1:1a282a44eb4:-7ffa" source="-15a64cb1:1a282a44eb2:-7ff6" target="-15a64cb1:1a282a44eb2:-7fd4" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fcd" parent="-15a64cb1:1a282a44eb4:-7ffa" source="-15a64cb1:1a282a44eb2:-7fd3" target="-15a64cb1:1a282a44eb2:-7ff3" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fcc" parent="-15a64cb1:1a282a44eb4:-7ffa" source="-15a64cb1:1a282a44eb2:-7fd2" target="-15a64cb1:1a282a44eb2:-7fdf" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fcb" parent="-15a64cb1:1a282a44eb4:-7ffa" source="-15a64cb1:1a282a44eb2:-7ff2" target="-15a64cb1:1a282a44eb2:-7fe3" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fca" parent="-15a64cb1:1a282a44eb4:-7ffa" source="-15a64cb1:1a282a44eb2:-7fe2" target="-15a64cb1:1a282a44eb2:-7fdc" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
            <ExplicitLink id="-15a64cb1:1a282a44eb2:-7fc9" parent="-15a64cb1:1a282a44eb4:-7ffa" source="-15a64cb1:1a282a44eb2:-7fde" target="-15a64cb1:1a282a44eb2:-7fda" style="" value="">
              <mxGeometry as="geometry">
                <Array as="points" />
              </mxGeometry>
            </ExplicitLink>
          </root>
        </mxGraphModel>
        <mxCell as="defaultParent" id="-15a64cb1:1a282a44eb4:-7ffa" parent="-15a64cb1:1a282a44eb3:-7ffa" />
      </SuperBlockDiagram>
    </SuperBlock>
    <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fc8" parent="-15a64cb1:1a282a44eb2:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitInputPort id="-15a64cb1:1a282a44eb2:-7fc7" parent="-15a64cb1:1a282a44eb2:-7ffa" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fc6" parent="-15a64cb1:1a282a44eb2:-7ffa" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
    <ExplicitOutputPort id="-15a64cb1:1a282a44eb2:-7fc5" parent="-15a64cb1:1a282a44eb2:-7ffa" ordering="2" dataType="REAL_MATRIX" dataColumns="1" dataLines="-1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CLKOUT_f">
    <EventOutBlock id="-33a5cc79:1a282a7e59d:-7ff2" parent="-33a5cc79:1a282a7e59f:-7ff3" interfaceFunctionName="CLKOUT_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="output" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="399.0" y="162.0" width="20.0" height="20.0" />
    </EventOutBlock>
    <ControlPort id="-33a5cc79:1a282a7e59d:-7ff1" parent="-33a5cc79:1a282a7e59d:-7ff2" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="IN_f">
    <ExplicitInBlock id="db9194:1a282b95d1f:-7ffb" parent="db9194:1a282b95d21:-7ffc" interfaceFunctionName="IN_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="input" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="1" />
        <data line="1" column="0" value="[-1 -2]" />
        <data line="2" column="0" value="-1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="60.0" y="0.0" width="40.0" height="40.0" />
    </ExplicitInBlock>
    <ExplicitOutputPort id="db9194:1a282b95d1f:-7ffa" parent="db9194:1a282b95d1f:-7ffb" ordering="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="OUT_f">
    <ExplicitOutBlock id="db9194:1a282b95d1f:-7ff3" parent="db9194:1a282b95d21:-7ffc" interfaceFunctionName="OUT_f" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="output" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="240.0" y="0.0" width="40.0" height="40.0" />
    </ExplicitOutBlock>
    <ExplicitInputPort id="db9194:1a282b95d1f:-7ff2" parent="db9194:1a282b95d1f:-7ff3" ordering="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="STEP">
    <BasicBlock id="-40e35737:1a282a27f17:-7ff3" parent="-40e35737:1a282a27f19:-7ff4" interfaceFunctionName="STEP" blockType="c" dependsOnU="0" dependsOnT="0" simulationFunctionName="step_func" simulationFunctionType="C_OR_FORTRAN" style="">
      <ScilabString as="exprs" height="3" width="1">
        <data line="0" column="0" value="1" />
        <data line="1" column="0" value="0" />
        <data line="2" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="1" width="2">
        <data line="0" column="0" realPart="0.0" />
        <data line="0" column="1" realPart="1.0" />
      </ScilabDouble>
      <ScilabDouble as="integerParameters" height="0" width="0" />
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="0.0" y="0.0" width="40.0" height="40.0" />
    </BasicBlock>
    <ExplicitOutputPort id="-40e35737:1a282a27f17:-7ff2" parent="-40e35737:1a282a27f17:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <ControlPort id="-40e35737:1a282a27f17:-7ff1" parent="-40e35737:1a282a27f17:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
    <CommandPort id="-40e35737:1a282a27f17:-7ff0" parent="-40e35737:1a282a27f17:-7ff3" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="1.0" style="" value="" />
  </Template>
  <Template gui="CLKOUTV_f">
    <EventOutBlock id="-15a64cb1:1a282a44eb2:-7fc1" parent="-15a64cb1:1a282a44eb4:-7fc4" interfaceFunctionName="CLKOUTV_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="output" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
    </EventOutBlock>
    <ControlPort id="-15a64cb1:1a282a44eb2:-7fc0" parent="-15a64cb1:1a282a44eb2:-7fc1" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="0.0" style="" value="" />
  </Template>
  <Template gui="CLKINV_f">
    <EventInBlock id="-15a64cb1:1a282a44eb2:-7fba" parent="-15a64cb1:1a282a44eb4:-7fbd" interfaceFunctionName="CLKINV_f" blockType="d" dependsOnU="0" dependsOnT="0" simulationFunctionName="input" simulationFunctionType="DEFAULT" style="">
      <ScilabString as="exprs" height="1" width="1">
        <data line="0" column="0" value="1" />
      </ScilabString>
      <ScilabDouble as="realParameters" height="0" width="0" />
      <ScilabInteger as="integerParameters" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="1" />
      </ScilabInteger>
      <Array as="objectsParameters" scilabClass="ScilabList" />
      <ScilabInteger as="nbZerosCrossing" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabInteger as="nmode" height="1" width="1" intPrecision="sci_int32">
        <data line="0" column="0" value="0" />
      </ScilabInteger>
      <ScilabDouble as="state" height="0" width="0" />
      <ScilabDouble as="dState" height="0" width="0" />
      <Array as="oDState" scilabClass="ScilabList" />
      <Array as="equations" scilabClass="ScilabList" />
      <mxGeometry as="geometry" x="120.0" y="0.0" width="40.0" height="40.0" />
    </EventInBlock>
    <CommandPort id="-15a64cb1:1a282a44eb2:-7fb9" parent="-15a64cb1:1a282a44eb2:-7fba" ordering="1" dataType="REAL_MATRIX" dataColumns="1" dataLines="1" initialState="-1.0" style="" value="" />
  </Template>
</XcosTemplates>